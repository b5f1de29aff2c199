# expect-line: 9:3
# expect-message: emitters: expected at most 64 emitters, got 65
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
emitters:
  - sphere: { center: [0.5, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.515, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.53, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.545, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.56, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.575, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.59, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.605, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.62, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.635, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.65, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.665, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.68, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.695, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.71, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.725, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.74, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.755, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.77, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.785, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.8, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.815, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.83, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.845, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.86, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.875, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.89, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.905, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.92, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.935, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.95, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.965, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.98, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [0.995, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.01, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.025, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.04, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.055, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.07, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.085, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.1, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.115, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.13, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.145, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.16, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.175, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.19, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.205, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.22, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.235, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.25, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.265, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.28, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.295, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.31, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.325, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.34, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.355, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.37, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.385, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.4, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.415, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.43, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.445, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
  - sphere: { center: [1.46, 0.7, 0.3], radius: 0.005 }
    velocity: [0, -1, 0]
