#!/usr/bin/python3
"""Writes a test stack with tifffile, in one of the layouts people produce.

The pixel values follow pinhole's test pattern (tests/unit/acquisition/storage/
storage_fixtures.hpp), so the C++ side can check every pixel it reads:
  uint16: (131 x + 257 y + 1031 z + 4099 c + 7) mod 65536
  uint8:  (x + 3 y + 7 z + 50 c) mod 256

usage: /usr/bin/python3 tifffile_write.py KIND OUT.tif
"""
import sys

import numpy as np
import tifffile

SIZE_Z, SIZE_C, SIZE_Y, SIZE_X = 5, 2, 20, 24


def pattern(dtype, size_c=SIZE_C):
    z, c, y, x = np.meshgrid(np.arange(SIZE_Z), np.arange(size_c), np.arange(SIZE_Y), np.arange(SIZE_X),
                             indexing="ij")
    if dtype == np.uint16:
        v = (131 * x + 257 * y + 1031 * z + 4099 * c + 7) % 65536
    else:
        v = (x + 3 * y + 7 * z + 50 * c) % 256
    return v.astype(dtype)  # axes ZCYX


def main():
    kind, out = sys.argv[1], sys.argv[2]
    ome_meta = {"axes": "ZCYX", "PhysicalSizeX": 0.2, "PhysicalSizeY": 0.2, "PhysicalSizeZ": 0.5,
                "PhysicalSizeXUnit": "\u00b5m", "PhysicalSizeYUnit": "\u00b5m", "PhysicalSizeZUnit": "\u00b5m",
                "Channel": {"Name": ["green", "red"]}}
    if kind == "ome16":
        tifffile.imwrite(out, pattern(np.uint16), photometric="minisblack", ome=True, metadata=ome_meta)
    elif kind == "ome8_tiled_zlib":
        tifffile.imwrite(out, pattern(np.uint8), photometric="minisblack", tile=(16, 16), compression="zlib",
                         ome=True, metadata=ome_meta)
    elif kind == "ome16_nm_bigendian":
        meta = dict(ome_meta, PhysicalSizeX=200.0, PhysicalSizeY=200.0, PhysicalSizeXUnit="nm",
                    PhysicalSizeYUnit="nm", PhysicalSizeZ=0.0005, PhysicalSizeZUnit="mm")
        tifffile.imwrite(out, pattern(np.uint16), photometric="minisblack", byteorder=">", ome=True, metadata=meta)
    elif kind == "ome16_bigtiff":
        tifffile.imwrite(out, pattern(np.uint16), photometric="minisblack", bigtiff=True, ome=True, metadata=ome_meta)
    elif kind == "imagej16":
        # tifffile's ImageJ hyperstacks are TZCYXS; give it ZCYX.
        tifffile.imwrite(out, pattern(np.uint16), imagej=True, resolution=(1 / 0.2, 1 / 0.2),
                         metadata={"axes": "ZCYX", "spacing": 0.5, "unit": "um"})
    elif kind == "imagej8_escaped_micron":
        tifffile.imwrite(out, pattern(np.uint8), imagej=True, resolution=(1 / 0.2, 1 / 0.2),
                         metadata={"axes": "ZCYX", "spacing": 0.5, "unit": "\\u00B5m"})
    elif kind == "plain8":
        tifffile.imwrite(out, pattern(np.uint8, 1)[:, 0], photometric="minisblack")
    elif kind == "shaped16_zcyx":
        # tifffile's default JSON description; the axes tell channels from z.
        tifffile.imwrite(out, pattern(np.uint16), photometric="minisblack", metadata={"axes": "ZCYX"})
    elif kind == "shaped8_no_axes":
        tifffile.imwrite(out, pattern(np.uint8), photometric="minisblack")
    elif kind == "plain16_cm":
        tifffile.imwrite(out, pattern(np.uint16, 1)[:, 0], photometric="minisblack",
                         resolution=(1e4 / 0.2, 1e4 / 0.2), resolutionunit="CENTIMETER")
    elif kind == "float32":
        tifffile.imwrite(out, pattern(np.uint16, 1)[:, 0].astype(np.float32), photometric="minisblack")
    elif kind == "rgb":
        tifffile.imwrite(out, np.zeros((SIZE_Z, SIZE_Y, SIZE_X, 3), np.uint8), photometric="rgb")
    else:
        sys.exit("unknown kind " + kind)


if __name__ == "__main__":
    main()
