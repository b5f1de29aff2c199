# expect-line: 5:17
# expect-message: output.mesh.adaptivity: expected a number in [0, 1], got 2
output:
  mesh:
    adaptivity: 2
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
