# expect-line: 4:21
# expect-message: solver.particle_spacing: expected a number in [1e-04, 0.6) (less than the smallest domain extent), got 0.7
solver:
  particle_spacing: 0.7
  kernel_radius: 1.4
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
