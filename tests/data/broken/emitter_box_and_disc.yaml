# expect-line: 10:5
# expect-message: emitters[0].disc: expected exactly one of box, sphere, disc, got box and disc
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - box: { min: [1, 0.2, 0.2], max: [1.2, 0.4, 0.4] }
    disc: { center: [1, 0.4, 0.3], radius: 0.05 }
    speed: 1
