# Several objects spread over the 398 x 398 um field of sim-2048.yaml:
# seeded ellipsoids at random orientations and beads, none overlapping.
name: objects-2048
description: 24 CMFDA ellipsoids and 8 CMFDA beads over a 2048 x 2048 field
bleaching: {CMFDA: 0.0004}
objects:
  - type: ellipsoid
    name: ellipsoid
    count: 24
    region_um: {min: [15, 15, 9], max: [383, 383, 17]}
    margin_um: 2.0
    semi_axes_um: [8.0, 5.5, 4.0]
    semi_axes_sd_pct: 15
    orientation_deg: random
    dyes: [CMFDA]
  - type: bead
    name: bead
    count: 8
    region_um: {min: [15, 15, 9], max: [383, 383, 17]}
    diameter_um: 10
    dyes: [CMFDA]
