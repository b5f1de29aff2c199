# A paddle turns twice in a square tank and stirs the water around it (about 10,000 particles):
# an ordinary box collider with keyframed rotation; the water it touches takes its velocity.
name: paddle

output:
  fps: 30
  frames: 120
  preview: { enabled: true }

solver:
  particle_spacing: 0.025

domain:
  min: [0, 0, 0]
  max: [0.8, 0.5, 0.8]

fluid:
  - box: { min: [0, 0, 0], max: [0.8, 0.25, 0.8] }

colliders:
  - box: { min: [0.22, 0.04, 0.385], max: [0.58, 0.45, 0.415] }
    animation:
      keys:
        - { time: 0, rotate: [0, 0, 0] }
        - { time: 1, rotate: [0, 90, 0] }
        - { time: 4, rotate: [0, 720, 0] }
      interpolation: smooth
