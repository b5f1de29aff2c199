# expect-line: 9:50
# expect-message: colliders[0].mesh.scale[1]: expected a number in [1e-06, 1000000], got 2e6
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - mesh: { file: ../meshes/cube.obj, scale: [1, 2e6, 1] }
