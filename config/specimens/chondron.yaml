# An articular-cartilage chondron as in the report: a CMFDA-filled chondrocyte
# inside a Texas-Red pericellular capsule (type VI collagen). The capsule is the
# shell between the cell and an irregular outer surface. Truth: "cell" (the
# chondrocyte), "capsule" (the pericellular volume) and "chondron" (the total).
name: chondron
description: Chondrocyte (CMFDA) in an irregular Texas-Red capsule, tilted
bleaching: {CMFDA: 0.002, Texas Red: 0.001}
objects:
  - type: chondron
    name: chondron
    centre_um: [49.8, 49.8, 9.2]
    orientation_deg: [25, 30, 10]     # yaw, pitch, roll
    cell: {semi_axes_um: [6.0, 4.5, 3.5], dye: CMFDA}
    capsule: {thickness_um: 1.5, dye: Texas Red, irregularity: 0.08}
