# A chondron on an argon-laser confocal (config/hardware/sim-argon.yaml):
# CMFDA at 488 nm, Texas Red at 514 nm, frame-sequential, dual pass. At 514 nm
# CMFDA still absorbs, and its emission tail reaches the red band, so the cell
# shows in the capsule channel; Texas Red, weakly excited at 488 nm, shows a
# little in the green one. The matrix comes from single-stain beads imaged with
# this plan (bead-cmfda.yaml, bead-texas-red.yaml), and the two channels are
# unmixed and bleach-normalised before they are measured (docs/measurement.md,
# "Chondron compartments: bleed-through and bleaching").
name: chondron-argon
description: Chondron, CMFDA cell + Texas Red capsule on an argon laser, dual-pass 116 slices, unmixed
hardware: ../hardware/sim-argon.yaml
simulation: {specimen: ../specimens/chondron-fading.yaml}
stack:
  start_um: 0.0
  step_um: 0.1311
  slices: 116
  passes: 2
  settle: {time_ms: 2}
  backlash: {overshoot_um: 1.0}
detector:
  format: mono8
  roi: {x: 216, y: 216, width: 80, height: 80}
channel_order: frame-sequential
chondron:
  cell: green
  capsule: red
  unmixing: {matrix: ../calibration/argon-bleedthrough.yaml}
  bleach_normalisation: true
channels:
  - name: green
    dye: CMFDA
    laser_line_nm: 488
    laser_power_pct: 20
    emission_nm: [505, 600]
    gain: 580
    offset: 8
    pixel_dwell_us: 2.0
    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}
  - name: red
    dye: Texas Red
    laser_line_nm: 514
    laser_power_pct: 100
    emission_nm: [560, 660]
    gain: 625
    offset: 8
    pixel_dwell_us: 2.0
    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}
