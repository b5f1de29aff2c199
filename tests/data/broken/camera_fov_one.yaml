# expect-line: 8:12
# expect-message: output.preview.camera.fov: expected a number in (1, 179), got 1
output:
  preview:
    camera:
      position: [3, 2, 4]
      look_at: [0.8, 0.4, 0.3]
      fov: 1
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
