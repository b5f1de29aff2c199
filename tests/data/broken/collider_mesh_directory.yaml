# expect-line: 10:19
# expect-message: is not a regular file
domain:
  min: [0, 0, 0]
  max: [1, 1, 1]
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.5] }
solver: { particle_spacing: 0.05 }
colliders:
  - mesh: { file: ../meshes }
