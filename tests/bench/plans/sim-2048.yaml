# The simulated confocal of config/hardware/sim.yaml with a 2048 x 2048 field
# (an sCMOS-sized frame), for the measurer benchmark's large 16-bit stack.
name: sim-confocal-2048
description: Simulated confocal, 63x/1.4 oil, 2048 x 2048 field
simulation:
  seed: 2048
  realtime: false
  dyes: ../../../config/dyes.yaml
  specimen: objects-2048.yaml
  objective: {na: 1.4, immersion_index: 1.518, sample_index: 1.518, coverslip_z_um: 0}
  pinhole_au: 1.0
  pixel_um: 0.1946
  field_px: [2048, 2048]
  faults: []
stage:
  driver: sim
  name: focus
  travel_um: [-100, 100]
  home_um: 0
  speed_um_per_s: 1000
  settle_time_ms: 5
  overshoot_fraction: 0.05
  backlash_um: 0.02
  position_noise_um: 0.002
  encoder_resolution_um: 0.001
detector:
  driver: sim
  name: pmt
  preset: bright
  default_pixel_dwell_us: 2
light_path:
  driver: sim
  name: lasers
  laser_lines_nm: [405, 488, 561, 640]
