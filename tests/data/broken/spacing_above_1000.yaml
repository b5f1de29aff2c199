# expect-line: 4:21
# expect-message: solver.particle_spacing: expected a number in [1e-04, 1000], got 1500
solver:
  particle_spacing: 1500
domain:
  min: [0, 0, 0]
  max: [4000, 4000, 4000]
fluid:
  - box: { min: [0, 0, 0], max: [2000, 2000, 2000] }
