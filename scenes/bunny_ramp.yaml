# A bunny of water (a closed mesh filled on the lattice) drops onto a mesh ramp and splashes down
# it (about 3,500 particles). Both meshes are in scenes/meshes (scripts/dev/make_example_meshes.py).
name: bunny_ramp

output:
  fps: 30
  frames: 60
  preview: { enabled: true }

solver:
  particle_spacing: 0.0125

domain:
  min: [0, 0, 0]
  max: [1.4, 0.9, 0.6]

fluid:
  - mesh: { file: meshes/bunny.obj, scale: 2.2, rotate: [0, 20, 0], translate: [0.25, 0.52, 0.3] }

colliders:
  - mesh: { file: meshes/ramp.obj, translate: [0.05, 0, 0.1] }
    friction: 0.05
