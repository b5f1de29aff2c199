# expect-line: 5:12
# expect-message: output.preview.width: expected an integer in [16, 8192], got 8193
output:
  preview:
    width: 8193
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
