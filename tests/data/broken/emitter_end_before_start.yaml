# expect-line: 12:10
# expect-message: emitters[0].end: expected a number in (2, 1000000] (after start), got 1
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - disc: { center: [1, 0.4, 0.3], radius: 0.05 }
    speed: 1
    start: 2
    end: 1
