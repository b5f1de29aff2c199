# expect-line: 5:9
# expect-message: solver.artificial_pressure.dq: expected a number in (0, 1), got 0
solver:
  artificial_pressure:
    dq: 0
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
