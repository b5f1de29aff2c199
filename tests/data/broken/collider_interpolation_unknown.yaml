# expect-line: 12:22
# expect-message: colliders[0].animation.interpolation: expected one of linear, smooth, got "cubic"
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - sphere: { center: [0.8, 0.2, 0.3], radius: 0.1 }
    animation:
      keys: [{ time: 0 }, { time: 1, translate: [0.1, 0, 0] }]
      interpolation: cubic
