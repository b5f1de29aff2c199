# expect-line: 7:11
# expect-message: fluid[0].mesh: expected a closed mesh to fill with fluid, got one with 4 edges that have only one face
domain:
  min: [0, 0, 0]
  max: [2, 2, 2]
fluid:
  - mesh: { file: ../meshes/open_box.obj }
solver: { particle_spacing: 0.05 }
