# A small dam break for the DCC tests (Blender, ParaView): 700 particles, 6 frames, two colliders,
# every output a DCC tool reads.
name: small_dam
output:
  fps: 12.5   # not Blender's default and not whole: the importer must set fps and fps_base
  frames: 5
  particles: { format: [vtu, ply] }
  surface: { enabled: true, velocity_grid: true }
solver:
  particle_spacing: 0.04
domain:
  min: [0, 0, 0]
  max: [0.8, 0.6, 0.4]
fluid:
  - box: { min: [0, 0, 0], max: [0.28, 0.4, 0.4] }
colliders:
  - box: { min: [0.6, 0, 0.1], max: [0.7, 0.15, 0.3] }
  - sphere: { center: [0.45, 0.1, 0.2], radius: 0.06 }
