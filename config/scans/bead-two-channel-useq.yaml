# A useq-schema MDASequence (as pymmcore-plus writes one) that pinhole scans:
# the layered bead in two channels, each a whole stack in turn ('c' before 'z'
# in axis_order), z from 0 to 18.5 um in 0.5 um steps (38 slices, stage
# positions). What useq does not describe is under metadata.pinhole; each
# config name is mapped to a pinhole channel there (docs/scan-plans.md, "Plans
# from useq-schema").
axis_order: tpgcz
z_plan: {top: 18.5, bottom: 0.0, step: 0.5}
channels:
  - {config: green, group: Channel}
  - {config: red, group: Channel}
metadata:
  pinhole:
    name: bead-two-channel-useq
    description: Layered 15 um bead, CMFDA and Texas Red stacks, from a useq-schema sequence
    hardware: ../hardware/sim.yaml
    simulation: {specimen: ../specimens/bead-layered.yaml}
    stack: {settle: {time_ms: 2}}
    detector:
      format: mono8
      roi: {x: 192, y: 192, width: 128, height: 128}
    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}
    channels:
      green: {dye: CMFDA, laser_line_nm: 488, laser_power_pct: 100, emission_nm: [500, 550], gain: 500,
              offset: 8, pixel_dwell_us: 4.0}
      red: {dye: Texas Red, laser_line_nm: 561, laser_power_pct: 100, emission_nm: [600, 660], gain: 500,
            offset: 8, pixel_dwell_us: 4.0}
