# expect-line: 11:5
# expect-message: emitters[0].speed: give either velocity or speed, not both
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - disc: { center: [1, 0.4, 0.3], radius: 0.05 }
    velocity: [0, 1, 0]
    speed: 1
