# A swelling experiment: three chondrons in one field, their chondrocytes
# (CMFDA, green) measured live every 30 s for 20 minutes of the simulator's
# clock while a hypotonic challenge at 45 s swells them and they regulate back
# (config/specimens/chondrocytes-osmotic.yaml). Each cell keeps one track
# through the series; the report and NAME.tracks.csv give every cell's volume,
# area and sphericity at every point, with the simulator's truth
# (docs/time-lapse.md).
name: chondrocyte-osmotic-timelapse
description: Three chondrocytes through a hypotonic challenge, a stack every 30 s for 20 min
hardware: ../hardware/sim.yaml
simulation: {specimen: ../specimens/chondrocytes-osmotic.yaml}
time: {interval_s: 30, duration_s: 1200}
stack:
  start_um: 2.0
  step_um: 0.19
  slices: 68
  passes: 2             # the level from pass 1, so each point is measured while pass 2 is taken
  settle: {time_ms: 2}
detector:
  format: mono8
  roi: {x: 165, y: 192, width: 256, height: 128}
channels:
  - name: green
    dye: CMFDA
    laser_line_nm: 488
    laser_power_pct: 100
    emission_nm: [500, 550]
    gain: 500
    offset: 8
    pixel_dwell_us: 1.0
    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}
