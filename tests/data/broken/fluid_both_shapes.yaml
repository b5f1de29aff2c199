# expect-line: 8:5
# expect-message: fluid[0].sphere: expected exactly one of box, sphere, mesh, vdb, got box and sphere
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
    sphere: { center: [1.2, 0.5, 0.3], radius: 0.1 }
