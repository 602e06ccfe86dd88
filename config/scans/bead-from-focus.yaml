# A stack placed relative to wherever the microscopist focused: from 1 um below
# the focus to 19.5 um above it, so the same plan follows the sample when the
# stage starts elsewhere. The engine reads the stage at scan start, scans the
# grid offset by that position, and returns the stage there afterwards. On the
# simulator the stage starts at its home (config/hardware/sim.yaml: 0 um, the
# coverslip), below the bead centred at 9.2 um.
name: bead-from-focus
description: 15 um bead, quick 128 x 128 geometry, z from the focus - 1 um to + 19.5 um
hardware: ../hardware/sim.yaml
stack:
  relative_to: focus
  start_um: -1.0
  stop_um: 19.5
  step_um: 0.5
  settle: {time_ms: 2}
  backlash: {overshoot_um: 1.0}
detector:
  format: mono8
  roi: {x: 192, y: 192, width: 128, height: 128}
channels:
  - name: red
    dye: Texas Red
    laser_power_pct: 100
    gain: 500
    offset: 8
    pixel_dwell_us: 4.0
    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}
