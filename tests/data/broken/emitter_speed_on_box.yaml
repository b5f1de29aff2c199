# expect-line: 10:5
# expect-message: emitters[0].speed: unknown key for a box or sphere emitter (speed is a disc's, along its normal); give velocity
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - box: { min: [1, 0.2, 0.2], max: [1.2, 0.4, 0.4] }
    speed: 1
