# Bleed-through of each dye into the other channel (pinhole calibrate bleedthrough).
# mixing[c][d]: dye d's signal in channel c per unit of its signal in its own channel;
# unmixing applies the inverse to every voxel pair (docs/measurement.md).
kind: bleedthrough-matrix
channels: ["green", "red"]
dyes: ["CMFDA", "Texas Red"]
mixing:
  - [1, 0.00824506]
  - [0.389914, 1]
standard_error:
  - [0, 4.36e-05]
  - [0.000403, 0]
calibration:
  - {dye: "CMFDA", stack: "out/calibration/bead-cmfda.ome.tif", voxels: 100299, slope: 0.389914, standard_error: 0.000403, own_background: 8.012, other_background: 8.009, own_level: 196}
  - {dye: "Texas Red", stack: "out/calibration/bead-texas-red.ome.tif", voxels: 91874, slope: 0.00824506, standard_error: 4.36e-05, own_background: 8.009, other_background: 8.091, own_level: 216}
