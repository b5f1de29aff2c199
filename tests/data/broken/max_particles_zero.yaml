# expect-line: 4:18
# expect-message: solver.max_particles: expected auto or an integer in [1, 2147483647], got 0
solver:
  max_particles: 0
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
