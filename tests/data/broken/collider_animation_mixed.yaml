# expect-line: 11:30
# expect-message: belongs to keyed motion
domain:
  min: [0, 0, 0]
  max: [1, 1, 1]
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.5] }
solver: { particle_spacing: 0.05 }
colliders:
  - box: { min: [0.6, 0, 0], max: [0.8, 0.2, 0.2] }
    animation: { type: sine, keys: [] }
