# expect-line: 7:5
# expect-message: fluid[0]: expected exactly one of box, sphere, mesh, vdb, got none
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - velocity: [0, 0, 0]
