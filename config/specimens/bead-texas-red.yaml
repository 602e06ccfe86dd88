# A single-stain control: a 10 µm bead holding Texas Red only (see bead-cmfda.yaml).
name: bead-texas-red
description: 10 µm bead stained with Texas Red alone (bleed-through calibration)
objects:
  - type: bead
    name: bead
    centre_um: [49.8, 49.8, 7.5]
    diameter_um: 10
    dyes: [Texas Red]
