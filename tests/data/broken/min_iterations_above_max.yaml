# expect-line: 4:19
# expect-message: solver.min_iterations: expected an integer in [0, 20] (at most solver.max_iterations), got 30
solver:
  min_iterations: 30
  max_iterations: 20
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
