# A mixed rig: a V4L2 camera (/dev/video0, grey formats GREY or Y16) with the
# simulated focus stage and light path. V4L2 cameras free-run; each slice takes
# the first frame captured after the stage settled. `pinhole devices` lists the
# capture nodes.
name: v4l2-sim-stage
description: V4L2 camera + simulated z-stage and lasers
pixel_um: 0.2
simulation:
  seed: 1998
  realtime: false
  dyes: ../dyes.yaml
  specimen: ../specimens/bead.yaml
  objective: {na: 1.4, immersion_index: 1.518, sample_index: 1.518, coverslip_z_um: 0}
  pinhole_au: 1.0
  pixel_um: 0.2
  field_px: [640, 480]
  faults: []
stage:
  driver: sim
  name: focus
  travel_um: [-100, 100]
  home_um: 0
  speed_um_per_s: 1000
  settle_time_ms: 5
detector:
  driver: v4l2
  name: camera
  device: /dev/video0
  buffers: 4
light_path:
  driver: sim
  name: lasers
  laser_lines_nm: [405, 488, 561, 640]
