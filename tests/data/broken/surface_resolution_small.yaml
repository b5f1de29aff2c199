# expect-line: 5:17
# expect-message: output.surface.resolution: expected a number in [0.25, 16] (voxels per particle spacing), got 0.2
output:
  surface:
    resolution: 0.2
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
