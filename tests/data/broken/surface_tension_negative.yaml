# expect-line: 3:28
# expect-message: solver.surface_tension: expected a number in [0, 10], got -0.07
solver: { surface_tension: -0.07 }
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
