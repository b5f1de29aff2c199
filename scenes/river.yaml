# A river: a pipe (a disc emitter) pours water into the upstream end of a channel, the water flows
# around a rock (a mesh collider) and leaves at the downstream end (a sink through the far wall).
name: river

output:
  fps: 30
  frames: 120
  preview: { enabled: true }

solver:
  particle_spacing: 0.025

domain:
  min: [0, 0, 0]
  max: [2.0, 0.5, 0.6]

fluid:
  - box: { min: [0, 0, 0], max: [1.8, 0.1, 0.6] }

colliders:
  - mesh: { file: meshes/rock.obj, scale: 1.3, rotate: [0, 30, 0], translate: [0.9, 0.06, 0.3] }
    friction: 0.05

emitters:
  - disc: { center: [0.08, 0.25, 0.3], normal: [1, -0.25, 0], radius: 0.08 }
    speed: 1.5

sinks:
  - box: { min: [1.85, -0.1, -0.1], max: [2.1, 0.6, 0.7] }
