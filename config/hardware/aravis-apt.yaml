# A camera rig with a real focus drive: a GigE Vision / USB3 Vision camera
# through Aravis and a Thorlabs APT controller (TDC001/KDC101 with a Z8
# actuator) over USB. `pinhole devices` lists both with the lines to put here.
# There is no real light-path driver yet, so the lasers are the simulator's
# (they do not change the camera image).
name: aravis-apt
description: Aravis camera + Thorlabs APT z-stage (Z812, 34304 counts/mm)
pixel_um: 0.1
# The objective the camera images through, for the stack's OME Instrument
# (manufacturer, model, serial, magnification, na, immersion, correction; all optional).
objective: {manufacturer: Nikon, model: "CFI Plan Apo Lambda 60X Oil", magnification: 60, na: 1.4,
            immersion: oil, correction: PlanApo}
simulation:
  seed: 1
  realtime: true
  dyes: ../dyes.yaml
  specimen: ../specimens/bead.yaml
  objective: {na: 1.4, immersion_index: 1.518, sample_index: 1.518, coverslip_z_um: 0}
  pinhole_au: 1.0
  pixel_um: 0.1
  field_px: [512, 512]
  faults: []
stage:
  driver: thorlabs-apt
  name: focus
  serial: "83000001"         # the controller's USB serial (pinhole devices)
  channel: 1
  counts_per_um: 34.304      # Z8 actuators: 34304 encoder counts per mm
  travel_um: [0, 12000]      # Z812: 12 mm; every move is checked against it
  home_on_open: true
  timeouts_ms: {reply: 500, move: 30000, home: 60000}
detector:
  driver: aravis
  name: camera
  device: {serial: "CHANGE-ME"}   # or {id: ...} or {address: 192.168.1.20}
  buffers: 16
  trigger: plan
  gv: {packet_resend: true}
light_path:
  driver: sim
  name: lasers
  laser_lines_nm: [405, 488, 561, 640]
