# expect-line: 10:15
# expect-message: colliders[0].adhesion: expected a number in [0, 1], got 1.5
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - sphere: { center: [1, 0.3, 0.3], radius: 0.1 }
    adhesion: 1.5
