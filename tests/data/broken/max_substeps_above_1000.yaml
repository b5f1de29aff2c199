# expect-line: 4:17
# expect-message: solver.max_substeps: expected auto or an integer in [1, 1000], got 1001
solver:
  max_substeps: 1001
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
