# expect-line: 4:19
# expect-message: solver.max_iterations: expected an integer in [1, 1000], got 0
solver:
  max_iterations: 0
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
