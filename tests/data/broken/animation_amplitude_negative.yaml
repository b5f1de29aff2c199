# expect-line: 6:52
# expect-message: domain.animation.amplitude: expected a number in [0, 1.6) (less than the domain extent along x), got -0.1
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
  animation: { type: sine, wall: max_x, amplitude: -0.1 }
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
