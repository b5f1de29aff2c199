# expect-line: 4:16
# expect-message: solver.gravity[1]: expected a number in [-10000, 10000], got 10001
solver:
  gravity: [0, 10001, 0]
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
