# expect-line: 4:29
# expect-message: solver.artificial_pressure.k: expected a number in [0, 10], got 1e39
solver:
  artificial_pressure: { k: 1e39 }
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
