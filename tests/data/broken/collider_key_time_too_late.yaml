# expect-line: 11:35
# expect-message: colliders[0].animation.keys[1].time: expected a number in (0, 1000000] (after the previous key's time), got 2e6
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - sphere: { center: [0.8, 0.2, 0.3], radius: 0.1 }
    animation:
      keys: [{ time: 0 }, { time: 2e6, translate: [0.1, 0, 0] }]
