# expect-line: 9:48
# expect-message: colliders[0].mesh.rotate[0]: expected a number in [-100000, 100000] (degrees), got -2e5
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - mesh: { file: ../meshes/cube.obj, rotate: [-2e5, 0, 0] }
