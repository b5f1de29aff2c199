# expect-line: 5:13
# expect-message: output.preview.height: expected an integer in [16, 8192], got 15
output:
  preview:
    height: 15
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
