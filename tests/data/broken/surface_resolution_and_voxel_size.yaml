# expect-line: 5:5
# expect-message: output.surface.resolution: give either resolution or voxel_size, not both
output:
  surface:
    resolution: 3
    voxel_size: 0.01
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
