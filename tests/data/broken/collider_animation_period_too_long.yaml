# expect-line: 10:62
# expect-message: colliders[0].animation.period: expected a number in [0.001, 1000000], got 2e6
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - sphere: { center: [0.8, 0.2, 0.3], radius: 0.1 }
    animation: { type: sine, translate: [0.1, 0, 0], period: 2e6 }
