# expect-line: 4:29
# expect-message: invalid YAML: alias *spacing names no anchor before it
name: alias_unknown
solver: { particle_spacing: *spacing }
domain: { min: [0, 0, 0], max: [1, 1, 1] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.5] }
