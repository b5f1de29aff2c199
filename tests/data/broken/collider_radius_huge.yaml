# expect-line: 9:48
# expect-message: colliders[0].sphere.radius: expected a number in (0, 1000000], got 1e300
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
colliders:
  - sphere: { center: [0.5, 0.4, 0.3], radius: 1e300 }
