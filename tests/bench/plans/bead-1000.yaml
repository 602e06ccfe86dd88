# The same bead and 18.35 um z range as bead-70.yaml, sampled by 1000 slices
# 0.018354 um apart: each slice holds as much object as at 70 or 140 slices,
# so only the slice count changes in the memory benchmark.
name: bead-1000
description: 15 um bead, 512 x 512 x 1000
hardware: ../../../config/hardware/sim.yaml
dyes: ../../../config/dyes.yaml
stack:
  start_um: 0.0
  step_um: 0.018354
  slices: 1000
  settle: {time_ms: 2}
channels:
  - name: red
    dye: Texas Red
    laser_power_pct: 100
    gain: 500
    offset: 8
    pixel_dwell_us: 4.0
