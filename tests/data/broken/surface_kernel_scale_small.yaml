# expect-line: 5:19
# expect-message: output.surface.kernel_scale: expected a number in [1, 4] (kernel radius in particle spacings), got 0.5
output:
  surface:
    kernel_scale: 0.5
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
