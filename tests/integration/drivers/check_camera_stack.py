"""Reads an OME-TIFF written from an Aravis fake camera and prints JSON: shape,
dtype, per-plane PositionZ, and for every plane the base level of the fake's
test pattern (pixel (x, y) = (base + x + y) % 255, high byte in 16 bit), or
null when any pixel breaks it (a corrupt or misplaced frame)."""
import json
import sys
import xml.etree.ElementTree as ET

import numpy as np
import tifffile

with tifffile.TiffFile(sys.argv[1]) as tif:
    series = tif.series[0]
    data = series.asarray().reshape(-1, *series.shape[-2:])
    ome = ET.fromstring(tif.ome_metadata)
    ns = {"ome": ome.tag.split("}")[0].strip("{")}
    pixels = ome.find("ome:Image/ome:Pixels", ns)
    planes = sorted(pixels.findall("ome:Plane", ns), key=lambda p: (int(p.get("TheC")), int(p.get("TheZ"))))
    h, w = data.shape[-2:]
    ramp = np.add.outer(np.arange(h), np.arange(w))
    bases = []
    for plane in data:
        level = (plane >> 8) if plane.dtype == np.uint16 else plane
        base = int(level[0, 0])
        bases.append(base if np.array_equal(level, (base + ramp) % 255) else None)
    print(json.dumps({"shape": list(series.shape), "dtype": str(series.dtype), "is_ome": tif.is_ome,
                      "position_z": [float(p.get("PositionZ")) for p in planes], "pattern_base": bases}))
