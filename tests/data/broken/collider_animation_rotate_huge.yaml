# expect-line: 11:50
# expect-message: colliders[0].animation.keys[1].rotate[1]: expected a number in [-100000, 100000] (degrees), got 2e5
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - sphere: { center: [0.8, 0.2, 0.3], radius: 0.1 }
    animation:
      keys: [{ time: 0 }, { time: 4, rotate: [0, 2e5, 0] }]
