# A single-stain control: a 10 µm bead holding CMFDA only, imaged in both
# channels of a plan to measure how much CMFDA shows in the other channel
# (pinhole calibrate bleedthrough; docs/measurement.md).
name: bead-cmfda
description: 10 µm bead stained with CMFDA alone (bleed-through calibration)
objects:
  - type: bead
    name: bead
    centre_um: [49.8, 49.8, 7.5]
    diameter_um: 10
    dyes: [CMFDA]
