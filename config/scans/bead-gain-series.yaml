# The same bead scanned at four PMT gains, one scan after another: how the
# measured volume and area depend on the detector gain (signal level against
# shot noise and 8-bit quantisation) with the iso level chosen automatically.
# At 550 V the bead's plateau clips at 255 in 8 bits, the auto iso (half-way to
# the clipped plateau) drops relative to the true plateau, and the volume grows.
# Each scan writes its own NAME.ome.tif and NAME.report.json; `pinhole scan`
# prints a summary of all four at the end. Everything outside `scans:` is shared;
# each entry names the scan and changes only what differs (see docs/scan-plans.md).
name: bead-gain-series
description: 15 um bead, quick 128 x 128 x 38 geometry, PMT gain 400 to 550 V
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
scans:
  - name: bead-gain-400
    channels: [{name: red, gain: 400}]
  - name: bead-gain-450
    channels: [{name: red, gain: 450}]
  - name: bead-gain-500
  - name: bead-gain-550
    channels: [{name: red, gain: 550}]
