# expect-line: 9:11
# expect-message: emitters[0].disc: expected an emitter inside the domain [0, 0, 0]..[1.6, 0.8, 0.6], got [1, 0.74, 0.25]..[1, 0.8400000000000001, 0.35]
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - disc: { center: [1, 0.79, 0.3], normal: [1, 0, 0], radius: 0.05 }
    speed: 1
