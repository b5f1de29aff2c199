# expect-line: 5:17
# expect-message: output.surface.voxel_size: expected a number in (4e-07, 1.6] (more than 1/4000000 of the largest |coordinate|, at most the largest domain extent), got 2
output:
  surface:
    voxel_size: 2
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
