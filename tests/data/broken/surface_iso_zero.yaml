# expect-line: 5:10
# expect-message: output.surface.iso: expected a number in (0, 1), got 0
output:
  surface:
    iso: 0
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
