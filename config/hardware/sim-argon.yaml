# The simulated confocal of sim.yaml with the laser many 1998 instruments had: an
# argon ion laser alone (458, 488, 514 nm), so Texas Red is excited at 514 nm,
# where CMFDA still absorbs a third of its peak: the two channels bleed into each
# other (config/scans/chondron-argon.yaml, docs/measurement.md).
# Every section but `simulation` is what a real instrument's profile has; the
# sim-specific physics lives in `simulation` and in the device sections' own keys.
name: sim-confocal-argon
description: Simulated confocal with an argon-ion laser (458, 488, 514 nm), 63x/1.4 oil
# The objective as the stack's OME Instrument names it (every key optional);
# the simulator images through `simulation.objective`, whose NA it must match.
objective: {model: "63x/1.4 Oil (simulated)", magnification: 63, na: 1.4, immersion: oil, correction: PlanApo}
simulation:
  seed: 1998
  realtime: false               # true: waits really sleep (paces like the instrument)
  dyes: ../dyes.yaml
  specimen: ../specimens/bead.yaml
  objective: {na: 1.4, immersion_index: 1.518, sample_index: 1.518, coverslip_z_um: 0}
  pinhole_au: 1.0
  pixel_um: 0.1946
  field_px: [512, 512]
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
  # PMT voltage = the plan's gain (0 = the preset's default). bright: 700 V,
  # 9 ADU per photoelectron (x (V/700)^7). CMFDA at 488 nm, 10 % power, 2 µs dwell,
  # 500-550 nm: ~25 photons in the bead (~230 ADU at 700 V + offset); dim: 650 V
  # default (~130 ADU). Texas Red at 561 nm needs ~2x the power for the same level.
  preset: bright
  default_pixel_dwell_us: 2
light_path:
  driver: sim
  name: lasers
  laser_lines_nm: [458, 488, 514]
