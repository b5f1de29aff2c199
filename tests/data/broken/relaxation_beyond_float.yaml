# expect-line: 4:15
# expect-message: solver.relaxation: expected a number in [1e-30, 1e+30], got 1e39
solver:
  relaxation: 1e39
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
