# expect-line: 4:14
# expect-message: solver.vorticity: expected a number in [0, 100], got 1e39
solver:
  vorticity: 1e39
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
