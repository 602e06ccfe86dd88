name: dual
hardware: ../hardware/sim.yaml
stack: {start_um: 0.0, step_um: 0.8, slices: 20, passes: 2}
detector: {roi: {x: 192, y: 192, width: 128, height: 128}}
channels:
  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8, pixel_dwell_us: 4.0,
     measure: {iso: auto, min_object_um3: 10}}
