# The report's bead in one pass of 70 slices 0.2622 um apart (18.35 um), not
# measured while taken: input of the measurer's memory benchmark.
name: bead-70
description: 15 um bead, 512 x 512 x 70
hardware: ../../../config/hardware/sim.yaml
dyes: ../../../config/dyes.yaml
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
