# The benchmarks' dam break at production depth: a 0.8 x 1 x 1 m block of water collapses in a
# 2 x 1.5 x 1 m tank, 100,000 particles, 50 layers deep. Runs on one process or across MPI ranks
# (README, "Across machines"): the same files either way.
name: dam_break_100k

output:
  fps: 30
  frames: 60
  particles: { format: [vtu, ply] }

solver:
  particle_spacing: 0.02

domain:
  min: [0, 0, 0]
  max: [2.0, 1.5, 1.0]

fluid:
  - box: { min: [0, 0, 0], max: [0.8, 1.0, 1.0] }
