# The report's goal: a chondron imaged in two channels, frame-sequentially —
# the CMFDA-filled chondrocyte (green) and its Texas-Red pericellular capsule
# (red) — both measured live. Truth gives cell, capsule and total chondron volume;
# `chondron:` says which channel shows which, so the report derives the cell,
# total and pericellular volume of each chondron (docs/report-schema.md).
name: chondron-two-channel
description: Chondron, CMFDA cell + Texas Red capsule, dual-pass 140 slices, two channels
hardware: ../hardware/sim.yaml
simulation: {specimen: ../specimens/chondron.yaml}
stack:
  start_um: 0.0
  step_um: 0.1311
  slices: 140
  passes: 2
  settle: {time_ms: 2}
  backlash: {overshoot_um: 1.0}
detector:
  format: mono8
  roi: {x: 192, y: 192, width: 128, height: 128}
channel_order: frame-sequential
chondron: {cell: green, capsule: red}
channels:
  - name: green
    dye: CMFDA
    laser_line_nm: 488
    laser_power_pct: 10
    emission_nm: [500, 550]
    gain: 610
    offset: 8
    pixel_dwell_us: 4.0
    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}
  - name: red
    dye: Texas Red
    laser_line_nm: 561
    laser_power_pct: 100
    emission_nm: [600, 660]
    gain: 500
    offset: 8
    pixel_dwell_us: 4.0
    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}
