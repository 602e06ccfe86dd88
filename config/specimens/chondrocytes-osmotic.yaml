# Three chondrocytes (CMFDA-filled cells) of articular cartilage in one field,
# their long axes along the tissue's depth (z), as in a swelling experiment:
# at 45 s on the simulator's clock the medium turns hypotonic, each cell swells
# towards +25 % with a time constant of a minute and then regulates back
# towards +5 % (regulatory volume decrease, time constant 5 min). Every cell
# drifts 0.004 µm/s (0.12 µm between points 30 s apart). The dye bleaches
# slowly enough that 41 stacks leave about seven eighths of it. (A chondron's
# pericellular capsule would follow capsule_coupling of its cell's change;
# these cells are imaged without one.)
name: chondrocytes-osmotic
description: Three CMFDA chondrocytes through a hypotonic challenge at 45 s
bleaching: {CMFDA: 0.00005}
osmotic_challenge:
  at_s: 45
  swell_pct: 25
  regulated_pct: 5
  swell_time_constant_s: 60
  regulation_time_constant_s: 300
  capsule_coupling: 0.3
drift_um_per_s: 0.004
time_step_s: 1
objects:
  - type: ellipsoid
    name: chondrocyte-a
    centre_um: [44.0, 49.8, 8.2]
    orientation_deg: [20, 12, 5]
    semi_axes_um: [3.5, 3.0, 4.5]
    irregularity: 0.04
    dyes: [CMFDA]
  - type: ellipsoid
    name: chondrocyte-b
    centre_um: [56.5, 48.5, 8.2]
    orientation_deg: [-35, 8, 0]
    semi_axes_um: [3.6, 2.9, 4.0]
    irregularity: 0.04
    dyes: [CMFDA]
  - type: ellipsoid
    name: chondrocyte-c
    centre_um: [69.0, 50.8, 8.2]
    orientation_deg: [70, 10, -5]
    semi_axes_um: [3.3, 3.1, 4.6]
    irregularity: 0.04
    dyes: [CMFDA]
