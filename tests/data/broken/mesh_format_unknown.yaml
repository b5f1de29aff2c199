# expect-line: 4:26
# expect-message: output.mesh.formats[1]: expected one of ply, vtp, obj, got "stl"; did you mean "vtp"?
output:
  mesh: { formats: [ply, stl] }
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
