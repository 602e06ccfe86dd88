# The demo: the 1998 report's 140-slice acquisition of a 15 um bead, taken as two
# interleaved passes of 70 slices (0.2622 um apart, offset by half a step) merged
# into one grid of 0.1311 um steps. Measured live; the report has the ground truth.
name: bead-dual-pass
description: 15 um polystyrene bead, dual-pass 2 x 70 slices, measured live
hardware: ../hardware/sim.yaml
dyes: ../dyes.yaml
stack:
  start_um: 0.0
  step_um: 0.1311
  slices: 140
  passes: 2
  direction: up
  settle: {time_ms: 2, tolerance_um: 0.02, timeout_ms: 500}
  backlash: {overshoot_um: 1.0}   # approach every z from below
detector:
  format: mono8
  roi: {x: 0, y: 0, width: 512, height: 512}
channels:
  - name: red
    dye: Texas Red
    laser_line_nm: 561
    laser_power_pct: 100        # the report's "bright" set: ~170 photons in the interior
    emission_nm: [600, 660]
    gain: 500                   # PMT voltage: keeps the interior near 210 of 255
    offset: 8
    pixel_dwell_us: 4.0
    measure:
      iso: auto
      vertices: exact
      ambiguity: asymptotic
      min_object_um3: 10
      prefilter: gaussian-3d    # 0.25 um 3-D Gaussian against shot noise (the report used a 2-D median)
      blur_correction: psf      # undo the PSF's inward shift of the half-maximum surface
