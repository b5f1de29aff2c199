# expect-line: 4:13
# expect-message: solver.substeps: expected auto or an integer in [1, 100], got 101
solver:
  substeps: 101
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
