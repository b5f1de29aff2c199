# expect-line: 4:22
# expect-message: solver.max_density_error: expected a number in (0, 0.5), got 0.5
solver:
  max_density_error: 0.5
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
