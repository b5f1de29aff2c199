# expect-line: 5:16
# expect-message: output.surface.smoothing: expected an integer in [0, 100], got -1
output:
  surface:
    smoothing: -1
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
