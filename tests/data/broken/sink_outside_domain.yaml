# expect-line: 9:10
# expect-message: sinks[0].box: expected a volume overlapping the domain [0, 0, 0]..[1.6, 0.8, 0.6], got [2, 0, 0]..[2.5, 0.1, 0.6]
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
sinks:
  - box: { min: [2, 0, 0], max: [2.5, 0.1, 0.6] }
