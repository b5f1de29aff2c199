# expect-line: 5:9
# expect-message: domain.max[0]: expected a number in [-1000000, 1000000], got 1e308
domain:
  min: [0, 0, 0]
  max: [1e308, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
