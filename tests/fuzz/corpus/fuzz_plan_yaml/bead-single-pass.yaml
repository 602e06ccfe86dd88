# One pass of 70 slices at the report's 0.2622 um step over the same bead.
name: bead-single-pass
description: 15 um bead, single pass of 70 slices
hardware: ../hardware/sim.yaml
stack:
  start_um: 0.0
  step_um: 0.2622
  slices: 70
  settle: {time_ms: 2}
channels:
  - name: red
    dye: Texas Red
    laser_power_pct: 100
    gain: 500
    offset: 8
    pixel_dwell_us: 4.0
    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}
