# expect-line: 10:18
# expect-message: cannot read OpenVDB file
domain:
  min: [0, 0, 0]
  max: [1.5, 0.5, 0.5]
fluid:
  - box: { min: [1, 0, 0], max: [1.25, 0.25, 0.25] }
solver: { particle_spacing: 0.05 }
colliders:
  - vdb: { file: ../meshes/truncated.vdb }
