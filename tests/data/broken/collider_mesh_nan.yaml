# expect-line: 10:19
# expect-message: a vertex that is not a finite number
domain:
  min: [0, 0, 0]
  max: [1, 1, 1]
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.5] }
solver: { particle_spacing: 0.05 }
colliders:
  - mesh: { file: ../meshes/nan_vertex.obj }
