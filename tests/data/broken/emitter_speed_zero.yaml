# expect-line: 10:12
# expect-message: emitters[0].speed: expected a number in (0, 10000], got 0
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - disc: { center: [1, 0.5, 0.3], normal: [0, 1, 0], radius: 0.05 }
    speed: 0
