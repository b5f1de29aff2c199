# expect-line: 7:13
# expect-message: domain.animation.period: expected a number in [0.001, 1000000], got 0
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
  animation:
    period: 0
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
