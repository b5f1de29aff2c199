# expect-line: 4:41
# expect-message: output.surface.voxel_size: expected a number in (0.25, 1000] (more than 1/4000000 of the largest |coordinate|, at most the largest domain extent), got 0.01
output:
  surface: { enabled: true, voxel_size: 0.01 }
solver: { particle_spacing: 100 }
domain:
  min: [999000, 0, 0]
  max: [1000000, 1000, 1000]
fluid:
  - box: { min: [999000, 0, 0], max: [999500, 500, 500] }
