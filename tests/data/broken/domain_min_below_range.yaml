# expect-line: 4:9
# expect-message: domain.min[0]: expected a number in [-1000000, 1000000], got -2e6
domain:
  min: [-2e6, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
