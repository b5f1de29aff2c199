# expect-line: 4:18
# expect-message: solver.kernel_radius: expected a number in (0.02, 0.08] (1 to 4 x particle_spacing), got 0.1
solver:
  kernel_radius: 0.1
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
