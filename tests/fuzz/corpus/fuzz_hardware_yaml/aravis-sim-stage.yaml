# A mixed rig: a GenICam camera through Aravis, with the simulated focus stage
# and light path. The image content comes from the camera, the z positions from
# the (simulated) stage read-back. As written it uses Aravis's built-in Fake
# camera, so it runs anywhere; for a real camera drop `fake_interface` and name
# it in `device` (`pinhole devices` prints the line to use).
name: aravis-sim-stage
description: Aravis camera (Fake_1 here) + simulated z-stage and lasers
pixel_um: 0.1946
simulation:
  # Only the stage and the light path are simulated; the specimen is what the
  # simulated light path acts on and does not appear in the camera's images.
  seed: 1998
  realtime: false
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
  backlash_um: 0.0
  position_noise_um: 0.002
  encoder_resolution_um: 0.001
detector:
  driver: aravis
  name: camera
  fake_interface: true
  device: {id: Fake_1}
  buffers: 16
  trigger: plan            # the plan's choice: a software trigger per slice
light_path:
  driver: sim
  name: lasers
  laser_lines_nm: [405, 488, 561, 640]
