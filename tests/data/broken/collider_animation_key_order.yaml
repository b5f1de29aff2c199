# expect-line: 14:19
# expect-message: colliders[0].animation.keys[1].time: expected a number in (1, 1000000] (after the previous key's time), got 0.5
domain:
  min: [0, 0, 0]
  max: [1, 1, 1]
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.5] }
solver: { particle_spacing: 0.05 }
colliders:
  - box: { min: [0.6, 0, 0], max: [0.8, 0.2, 0.2] }
    animation:
      keys:
        - { time: 1, translate: [0, 0, 0] }
        - { time: 0.5, translate: [0.1, 0, 0] }
