# A long shallow tank; a paddle at its min_x end moves in and out and sends waves down the tank
# (about 10,000 particles). The paddle is an ordinary collider with the seed's sine motion.
name: wave_tank

output:
  fps: 30
  frames: 120

solver:
  particle_spacing: 0.025
  vorticity: 0.0
  viscosity: 0.02

domain:
  min: [0, 0, 0]
  max: [2.0, 0.6, 0.4]

fluid:
  - box: { min: [0, 0, 0], max: [2.0, 0.2, 0.4] }

colliders:
  - box: { min: [-0.1, -0.05, -0.05], max: [0.0, 0.65, 0.45] }   # behind the min_x wall at rest
    animation: { type: sine, translate: [0.2, 0, 0], period: 1.5 }
