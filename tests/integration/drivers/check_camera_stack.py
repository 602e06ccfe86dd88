"""Reads an OME-TIFF written from a fake camera and prints JSON: shape, dtype,
per-plane PositionZ, and for every plane the base level of the camera's test
pattern, or null when any pixel breaks it (a corrupt or misplaced frame).

--pattern aravis (default): Aravis's fake, pixel (x, y) = (base + x + y) % 255,
    the high byte in 16 bit.
--pattern fakev4l2: the V4L2 device model, (base + x + 2y) & 0xff in 8 bit and
    ((base + x + 2y) * 97) & 0xffff in 16 bit, base = the frame's sequence."""
import argparse
import json
import xml.etree.ElementTree as ET

import numpy as np
import tifffile


def aravis_base(plane, ramp):
    level = (plane >> 8) if plane.dtype == np.uint16 else plane
    base = int(level[0, 0])
    return base if np.array_equal(level, (base + ramp) % 255) else None


def fakev4l2_base(plane, ramp):
    y, x = np.indices(plane.shape)
    ramp2 = (x + 2 * y).astype(np.int64)
    if plane.dtype == np.uint16:
        base = (int(plane[0, 0]) * pow(97, -1, 65536)) & 0xFFFF  # 97 is odd: invertible mod 2^16
        expected = ((base + ramp2) * 97) & 0xFFFF
    else:
        base = int(plane[0, 0])
        expected = (base + ramp2) & 0xFF
    return base if np.array_equal(plane.astype(np.int64), expected) else None


parser = argparse.ArgumentParser()
parser.add_argument("stack")
parser.add_argument("--pattern", choices=["aravis", "fakev4l2"], default="aravis")
args = parser.parse_args()
base_of = aravis_base if args.pattern == "aravis" else fakev4l2_base

with tifffile.TiffFile(args.stack) as tif:
    series = tif.series[0]
    data = series.asarray().reshape(-1, *series.shape[-2:])
    ome = ET.fromstring(tif.ome_metadata)
    ns = {"ome": ome.tag.split("}")[0].strip("{")}
    pixels = ome.find("ome:Image/ome:Pixels", ns)
    planes = sorted(pixels.findall("ome:Plane", ns), key=lambda p: (int(p.get("TheC")), int(p.get("TheZ"))))
    h, w = data.shape[-2:]
    ramp = np.add.outer(np.arange(h), np.arange(w))
    print(json.dumps({"shape": list(series.shape), "dtype": str(series.dtype), "is_ome": tif.is_ome,
                      "position_z": [float(p.get("PositionZ")) for p in planes],
                      "pattern_base": [base_of(plane, ramp) for plane in data]}))
