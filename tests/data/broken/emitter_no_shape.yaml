# expect-line: 9:5
# expect-message: emitters[0]: expected exactly one of box, sphere, disc, got none
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - velocity: [1, 0, 0]
