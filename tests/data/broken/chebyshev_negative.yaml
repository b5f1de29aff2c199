# expect-line: 4:14
# expect-message: solver.chebyshev: expected a number in [0, 1), got -0.5
solver:
  chebyshev: -0.5
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
