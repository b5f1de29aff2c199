# expect-line: 4:17
# expect-message: solver.rest_density: expected a number in [0.1, 100000], got 2e5
solver:
  rest_density: 2e5
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
