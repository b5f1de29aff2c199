# expect-line: 10:15
# expect-message: emitters[0].velocity: expected a non-zero velocity (the emitter refills as its fluid moves out), got [0, 0, 0]
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - box: { min: [1, 0.2, 0.2], max: [1.2, 0.4, 0.4] }
    velocity: [0, 0, 0]
