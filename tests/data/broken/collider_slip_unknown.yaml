# expect-line: 10:11
# expect-message: colliders[0].slip: expected one of no_slip, free_slip, got "partial_slip"
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - sphere: { center: [0.8, 0.2, 0.3], radius: 0.1 }
    slip: partial_slip
