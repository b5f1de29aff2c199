# expect-line: 14:16
# expect-message: solver.iterations: expected auto or an integer in [1, 100], got "four"
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
name: broken
output:
   fps: 30
   frames: 90
solver:
   substeps: 2
   iterations: four
