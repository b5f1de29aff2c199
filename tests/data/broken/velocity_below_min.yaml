# expect-line: 8:16
# expect-message: fluid[0].velocity[0]: expected a number in [-10000, 10000], got -10001
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
    velocity: [-10001, 0, 0]
