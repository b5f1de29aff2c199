# expect-line: 5:19
# expect-message: output.particles.format[1]: expected one of vtu, ply, got "plx"; did you mean "ply"?
output:
  particles:
    format: [vtu, plx]
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
