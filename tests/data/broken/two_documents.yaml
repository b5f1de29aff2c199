# expect-line: 8:1
# expect-message: expected a single YAML document, got a second one
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
---
name: second
