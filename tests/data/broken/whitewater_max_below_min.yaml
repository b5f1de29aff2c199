# expect-line: 9:30
# expect-message: whitewater.wave_crest.max: expected a number in (3, 10000] (above min), got 2
domain:
  min: [0, 0, 0]
  max: [1.6, 0.8, 0.6]
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.8, 0.6] }
whitewater:
  wave_crest: { min: 3, max: 2 }
