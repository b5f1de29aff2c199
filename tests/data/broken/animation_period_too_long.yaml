# expect-line: 6:65
# expect-message: domain.animation.period: expected a number in [0.001, 1000000], got 2e6
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
  animation: { type: sine, wall: max_x, amplitude: 0.1, period: 2e6 }
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
