# expect-line: 4:8
# expect-message: solver.cfl: expected a number in (0, 2], got 0
solver:
  cfl: 0
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
