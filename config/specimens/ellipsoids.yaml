# Several ellipsoids at random orientations, placed without overlap by a seeded
# draw (the profile's seed), for orientation-dependence studies of the measurer.
name: ellipsoids
description: Six CMFDA ellipsoids and two Texas-Red spheres, seeded placement
bleaching: {CMFDA: 0.002, Texas Red: 0.001}
objects:
  - type: ellipsoid
    name: ellipsoid
    count: 6
    region_um: {min: [10, 10, 7], max: [90, 90, 11]}
    margin_um: 1.0
    semi_axes_um: [5.0, 3.5, 2.5]
    semi_axes_sd_pct: 10
    orientation_deg: random
    dyes: [CMFDA]
  - type: bead
    name: sphere
    count: 2
    region_um: {min: [10, 10, 7], max: [90, 90, 11]}
    diameter_um: 6
    dyes: [Texas Red]
