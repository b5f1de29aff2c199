# Every key of scene format v1 (the README's key table) set to a value other than its default (test_scene checks each one).
version: 1
name: full-scene_2

output:
  fps: 24
  frames: 48
  particles: false
  surface:
    enabled: true
    method: anisotropic
    voxel_size: 0.015
    kernel_scale: 3
    iso: 0.4
    smoothing: 2
    density_grid: true
    velocity_grid: true
    half_float: true
  mesh:
    enabled: true
    formats: [obj, ply]
    adaptivity: 0.25
  preview:
    enabled: true
    width: 320
    height: 240
    camera:
      position: [3, 2, 4]
      look_at: [0.8, 0.4, 0.3]
      fov: 50
  checkpoint_every: 10
  checkpoint_keep: 5

solver:
  substeps: 3
  cfl: 0.3
  max_substeps: 12
  iterations: 6
  max_density_error: 0.005
  min_iterations: 1
  max_iterations: 40
  chebyshev: 0.7
  gravity: [0, 0, -9.81]
  particle_spacing: 0.025
  kernel_radius: 0.0625
  rest_density: 998.2
  relaxation: 50
  artificial_pressure: { k: 0.05, n: 3, dq: 0.25 }
  vorticity: 0.001
  viscosity: 0.02
  surface_tension: 0.05
  max_particles: 90000

domain:
  min: [-0.1, 0, 0]
  max: [1.5, 0.8, 0.6]
  adhesion: 0.3
  animation:
    type: compress
    wall: both_z
    amplitude: 0.1
    period: 3.5

fluid:
  - box: { min: [-0.1, 0.0, 0.0], max: [0.3, 0.6, 0.6] }
    velocity: [0.5, 0, 0]
  - sphere: { center: [1.2, 0.5, 0.3], radius: 0.1 }

colliders:
  - box: { min: [0.8, -0.1, 0.2], max: [0.9, 0.2, 0.4] }
  - sphere: { center: [1.0, 0.2, 0.3], radius: 0.08 }
    adhesion: 0.8

emitters:
  - disc: { center: [0.5, 0.3, 0.3], normal: [3, 4, 0], radius: 0.05 }
    speed: 2
  - box: { min: [0.6, 0.5, 0.2], max: [0.7, 0.6, 0.3] }
    velocity: [0, -1, 0]
    start: 0.5
    end: 1.5
  - sphere: { center: [1.2, 0.6, 0.3], radius: 0.05 }
    velocity: [0.5, 0, 0]

sinks:
  - box: { min: [1.4, -0.1, 0], max: [1.6, 0.05, 0.6] }
  - sphere: { center: [0.1, 0.1, 0.1], radius: 0.05 }

whitewater:
  enabled: true
  trapped_air: { min: 4, max: 16, rate: 500 }
  wave_crest: { min: 0.5, max: 3, rate: 700 }
  speed: { min: 0.5, max: 3 }
  lifetime: 1.5
  drag: 0.4
  buoyancy: 1.5
  bubble_drag: 0.3
  max_particles: 50000
