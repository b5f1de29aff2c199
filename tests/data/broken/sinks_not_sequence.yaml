# expect-line: 8:8
# expect-message: sinks: expected a sequence of sinks, got 3
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
sinks: 3
