# expect-line: 3:7
# expect-message: name: expected a name matching [A-Za-z0-9_-]+ of at most 128 characters, got ""
name: ""
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
