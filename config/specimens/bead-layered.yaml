# The report's bead as it really was: concentric layers of a green and a red dye,
# imaged one channel at a time. layer-1 is the core; dyes alternate from the core
# out, so with 5 layers the core, layer-3 and the outer layer-5 are green.
name: bead-layered
description: 15 µm bead, 5 alternating CMFDA / Texas Red layers of 1.5 µm
bleaching: {CMFDA: 0.002, Texas Red: 0.001}
objects:
  - type: bead
    name: bead
    centre_um: [49.8, 49.8, 9.2]
    diameter_um: 15
    diameter_sd_pct: 0          # the report's beads: 3 (a per-bead draw)
    layers: {count: 5, thickness_um: 1.5, dyes: [CMFDA, Texas Red]}
