# The full example scene of scene format v1 (the README's Scenes section lists every key), verbatim.
name: dam_break                  # output files are named after it; [A-Za-z0-9_-]+

output:
  fps: 30                        # frames per simulated second
  frames: 90                     # frames 0..frames are written; frame f is time f/fps
  particles: true                # VTU per frame + PVD index (default true)
  surface:                       # OpenVDB level set per frame
    enabled: false
    voxel_size: 0.01             # default: particle_spacing / 2
  preview:                       # OSMesa PNG per frame
    enabled: false
    width: 640
    height: 360
  checkpoint_every: 0            # frames between checkpoints; 0 = only at the end

solver:
  substeps: 2                    # solver steps per frame (dt = 1 / (fps * substeps))
  iterations: 4                  # density-constraint iterations per step
  gravity: [0, -9.81, 0]
  particle_spacing: 0.02         # initial lattice spacing; sets particle mass
  kernel_radius: 0.04            # default 2 x particle_spacing
  rest_density: 1000
  relaxation: 100                # constraint relaxation epsilon (default: solver's choice)
  artificial_pressure: { k: 0.1, n: 4, dq: 0.2 }   # dq as a fraction of kernel_radius; k: 0 disables
  vorticity: 0.0                 # vorticity-confinement epsilon; 0 disables
  viscosity: 0.01                # XSPH coefficient c; 0 disables

domain:                          # closed box; particles never leave it
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
  animation:                     # optional moving wall, as in the seed presentation's demo
    type: sine                   # sine | ramp | compress
    wall: max_x                  # min_x | max_x | min_z | max_z | both_x | both_z
    amplitude: 0.2               # metres of wall travel
    period: 2.0                  # seconds

fluid:                           # one or more initial volumes, filled on the lattice
  - box: { min: [0.0, 0.0, 0.0], max: [0.4, 0.8, 0.6] }
    velocity: [0, 0, 0]          # optional initial velocity
  - sphere: { center: [1.2, 0.5, 0.3], radius: 0.1 }

colliders:                       # optional static solids inside the domain
  - box: { min: [0.8, 0.0, 0.2], max: [0.9, 0.2, 0.4] }
  - sphere: { center: [1.0, 0.2, 0.3], radius: 0.08 }
