# expect-line: 4:22
# expect-message: output.surface.method: expected one of density, spray, anisotropic, got "splash"
output:
  surface: { method: splash }
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
