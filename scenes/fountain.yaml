# A fountain: a nozzle (a disc emitter) on a pedestal shoots a jet up and across the basin, the
# water falls back into it, and a drain (a sink) in the basin's far corner takes water away.
# About 3,700 particles at the start and 4,100 at the most (7,000 allocated: the sink's share is not
# known in advance); the jet runs for 2.5 s. Runs in about 15-25 s on 2 cores (surfacing included).
name: fountain

output:
  fps: 30
  frames: 90
  preview: { enabled: true }
  surface: { enabled: true }   # the level set: Blender renders the water from it

solver:
  particle_spacing: 0.025

domain:
  min: [0, 0, 0]
  max: [1.0, 1.0, 0.6]

fluid:
  - box: { min: [0, 0, 0], max: [1.0, 0.1, 0.6] }

colliders:
  - box: { min: [0.2, 0, 0.25], max: [0.3, 0.3, 0.35] }

emitters:
  - disc: { center: [0.25, 0.35, 0.3], normal: [0.35, 1, 0], radius: 0.05 }
    speed: 2.5
    end: 2.5

sinks:
  - box: { min: [0.85, 0, 0], max: [1.0, 0.04, 0.15] }

whitewater: { enabled: true }   # spray, foam and bubbles: whitewater/, white in the previews
