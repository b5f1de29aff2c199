# expect-line: 4:17
# expect-message: solver.max_substeps: expected auto or an integer in [1, 1000], got 0
solver:
  max_substeps: 0
domain:
  min: [0, 0, 0]
  max: [1, 1, 1]
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.5] }
