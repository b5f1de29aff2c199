# expect-line: 11:10
# expect-message: emitters[0].end: expected a number in (0, 1000000] (after start), got 2e6
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - box: { min: [1, 0.5, 0.2], max: [1.1, 0.6, 0.3] }
    velocity: [0, -1, 0]
    end: 2e6
