# expect-line: 10:18
# expect-message: cannot read OpenVDB file
domain:
  min: [0, 0, 0]
  max: [1, 1, 1]
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.5] }
solver: { particle_spacing: 0.05 }
colliders:
  - vdb: { file: ../meshes/cube.obj }
