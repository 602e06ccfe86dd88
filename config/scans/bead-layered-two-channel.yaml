# The report's verification bead as it really was: alternating green (CMFDA)
# and red (Texas Red) layers, each channel a whole stack in turn (stack-sequential).
# Each channel sees its own layers; the outer layer's channel encloses the whole bead.
name: bead-layered-two-channel
description: Layered 15 um bead, CMFDA and Texas Red layers imaged stack-sequentially
hardware: ../hardware/sim.yaml
simulation: {specimen: ../specimens/bead-layered.yaml}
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
channel_order: stack-sequential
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
