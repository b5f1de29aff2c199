# expect-line: 4:8
# expect-message: output.fps: expected a number in [0.01, 1000], got 1001
output:
  fps: 1001
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
