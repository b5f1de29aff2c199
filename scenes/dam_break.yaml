# A column of water collapses along a long tank: the classic PBF dam break, about 10,000 particles.
name: dam_break

output:
  fps: 30
  frames: 90
  particles: { format: [vtu, ply] }   # VTU + PVD for ParaView, PLY for Blender and Houdini
  surface: { enabled: true }
  preview: { enabled: true }

solver:
  particle_spacing: 0.025

domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.5]

fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }

whitewater: { enabled: true }   # spray, foam and bubbles: whitewater/, white in the previews
