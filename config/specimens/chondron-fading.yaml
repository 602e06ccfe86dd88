# The chondron of chondron.yaml, smaller and under live-cell bleaching: CMFDA
# (a fluorescein) fades several times faster than Texas Red (a sulforhodamine).
# With config/scans/chondron-argon.yaml CMFDA keeps about half its signal by the
# last plane and Texas Red about 90 % (docs/measurement.md).
name: chondron-fading
description: Chondrocyte (CMFDA) in an irregular Texas-Red capsule, fading CMFDA
bleaching: {CMFDA: 0.006, Texas Red: 0.005}
objects:
  - type: chondron
    name: chondron
    centre_um: [49.8, 49.8, 7.5]
    orientation_deg: [25, 30, 10]
    cell: {semi_axes_um: [4.5, 3.5, 3.0], dye: CMFDA}
    capsule: {thickness_um: 1.2, dye: Texas Red, irregularity: 0.08}
