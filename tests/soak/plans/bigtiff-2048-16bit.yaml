# A stack over 4 GiB, so written as BigTIFF: 2048 x 2048 16-bit (8 MiB a plane),
# two interleaved passes of 260 slices = 520 planes, 4.36 GB. Run by
# tests/soak/bigtiff_soak.sh, not by `make test`.
name: bigtiff-2048-16bit
description: 2048 x 2048 x 520 16-bit dual-pass stack over 4 GiB (BigTIFF)
hardware: ../../bench/plans/sim-2048.yaml
dyes: ../../../config/dyes.yaml
stack:
  start_um: 0.0
  step_um: 0.05
  slices: 520
  passes: 2
  settle: {time_ms: 2}
detector:
  format: mono16
  roi: {x: 0, y: 0, width: 2048, height: 2048}
channels:
  - name: green
    dye: CMFDA
    laser_line_nm: 488
    laser_power_pct: 10
    gain: 650
    offset: 8
    emission_nm: [500, 550]
    pixel_dwell_us: 2.0
    measure:
      iso: auto
      prefilter: none
      min_object_um3: 10
