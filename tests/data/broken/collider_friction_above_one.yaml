# expect-line: 10:15
# expect-message: colliders[0].friction: expected a number in [0, 1], got 1.5
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - sphere: { center: [0.8, 0.2, 0.3], radius: 0.1 }
    friction: 1.5
