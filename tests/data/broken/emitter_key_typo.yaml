# expect-line: 10:5
# expect-message: emitters[0].sped: unknown key; did you mean "speed"?
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - disc: { center: [1, 0.4, 0.3], radius: 0.05 }
    sped: 1
