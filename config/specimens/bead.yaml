# The 1998 report's verification bead: a 15 µm polystyrene bead, centred in the
# report's 99.6 x 99.6 x 18.35 µm data set. Both dyes fill the whole bead, so each
# channel measures the whole bead (truth V = 1767.15 µm³, A = 706.86 µm²);
# bead-layered.yaml has the alternating red and green layers.
name: bead
description: 15 µm bead stained with CMFDA and Texas Red throughout
# Dye in polystyrene is well protected: slow bleaching (rate per unit dose, see sim/specimen.hpp).
bleaching: {CMFDA: 0.0004, Texas Red: 0.0002}
objects:
  - type: bead
    name: bead
    centre_um: [49.8, 49.8, 9.2]
    diameter_um: 15
    dyes: [CMFDA, Texas Red]
