name: gain-series
hardware: ../hardware/sim.yaml
stack: {start_um: 0.0, step_um: 0.5, slices: 8}
detector: {format: mono8, roi: {x: 192, y: 192, width: 64, height: 64}}
channels:
  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8, pixel_dwell_us: 4.0,
     measure: {iso: auto, min_object_um3: 10}}
scans:
  - name: gain-400
    channels: [{name: red, gain: 400}]
  - name: gain-500
    dyes: ../dyes.yaml
  - {name: gain-550, stack: {slices: 4}, channels: [{name: red, gain: 550}]}
