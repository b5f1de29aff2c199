# expect-line: 4:11
# expect-message: output.frames: expected an integer in [0, 1000000], got -1
output:
  frames: -1
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
