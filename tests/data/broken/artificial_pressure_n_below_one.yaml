# expect-line: 5:8
# expect-message: solver.artificial_pressure.n: expected a number in [1, 8], got 0.5
solver:
  artificial_pressure:
    n: 0.5
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
