# expect-line: 4:21
# expect-message: solver.particle_spacing: expected a spacing of at least 62.5 (1000 float32 steps: positions near 1e+06 m are 0.0625 m apart in float32; move the domain nearer the origin), got 0.02
solver:
  particle_spacing: 0.02
domain:
  min: [999999, 0, 0]
  max: [1000000, 0.8, 0.6]
fluid:
  - box: { min: [999999, 0, 0], max: [999999.4, 0.8, 0.6] }
