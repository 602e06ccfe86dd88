# A quick look at the bead: a 128 x 128 ROI around it and 0.5 um steps, one pass.
# Seconds on the simulator; what the CLI and daemon tests scan.
name: bead-quick
description: 15 um bead, quick 128 x 128 x 38 preview
hardware: ../hardware/sim.yaml
stack:
  start_um: 0.0
  step_um: 0.5
  slices: 38
  settle: {time_ms: 2}
detector:
  format: mono8
  roi: {x: 192, y: 192, width: 128, height: 128}
channels:
  - name: red
    dye: Texas Red
    laser_power_pct: 100
    gain: 500
    offset: 8
    pixel_dwell_us: 4.0
    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}
