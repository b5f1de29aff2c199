# expect-line: 4:41
# expect-message: output.preview.camera.position[2]: expected a number in [-1000000, 1000000], got 1e300
output:
  preview: { camera: { position: [0, 0, 1e300], look_at: [0, 0, 0] } }
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
