# expect-line: 7:48
# expect-message: fluid[0].sphere.radius: expected a number in (0, 1000000], got 0
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - sphere: { center: [0.5, 0.4, 0.3], radius: 0 }
