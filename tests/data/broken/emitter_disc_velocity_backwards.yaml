# expect-line: 10:15
# expect-message: emitters[0].velocity: expected a velocity leaving the disc (velocity . normal > 0, normal [0, 1, 0]), got [0, -1, 0]
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - disc: { center: [1, 0.4, 0.3], normal: [0, 1, 0], radius: 0.05 }
    velocity: [0, -1, 0]
