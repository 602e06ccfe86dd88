# The measurer benchmark's large stack: 2048 x 2048 x 100, 16-bit, the objects
# of objects-2048.yaml (given to `pinhole simulate`), not measured while taken.
name: objects-2048-16bit
description: 2048 x 2048 x 100 16-bit stack, several objects
hardware: sim-2048.yaml
dyes: ../../../config/dyes.yaml
stack:
  start_um: 0.0
  step_um: 0.2622
  slices: 100
  settle: {time_ms: 2}
detector:
  format: mono16
  roi: {x: 0, y: 0, width: 2048, height: 2048}
channels:
  - name: green
    dye: CMFDA
    laser_line_nm: 488
    laser_power_pct: 10
    gain: 650                   # PMT voltage: interior near half of the 16-bit range
    offset: 8
    emission_nm: [500, 550]
    pixel_dwell_us: 2.0
