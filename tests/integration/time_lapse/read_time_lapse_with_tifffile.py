"""Prints what tifffile sees in a time-lapse stack as JSON: the series' shape
and axes (tifffile drops axes of length 1, so a single channel reads TZYX;
"full_axes" and "full_shape" keep them, without the samples axis), SizeT, and each plane's TheT and DeltaT in file order; and the mean
of every time point's planes (so a test can see they are each point's own)."""
import json
import sys
import xml.etree.ElementTree as ET

import tifffile

with tifffile.TiffFile(sys.argv[1]) as tif:
    series = tif.series[0]
    ome = ET.fromstring(tif.ome_metadata)
    ns = {"ome": ome.tag.split("}")[0].strip("{")}
    pixels = ome.find("ome:Image/ome:Pixels", ns)
    planes = pixels.findall("ome:Plane", ns)
    data = series.asarray()
    full_axes = series.get_axes(False)
    full_shape = list(series.get_shape(False))
    if full_axes.endswith("S") and full_shape[-1] == 1:
        full_axes, full_shape = full_axes[:-1], full_shape[:-1]
    out = {"shape": list(series.shape), "axes": series.axes, "full_axes": full_axes, "full_shape": full_shape,
           "is_bigtiff": tif.is_bigtiff,
           "SizeT": int(pixels.get("SizeT")), "DimensionOrder": pixels.get("DimensionOrder"),
           "the_t": [int(p.get("TheT")) for p in planes],
           "delta_t": [float(p.get("DeltaT")) for p in planes],
           "point_means": [float(data[t].mean()) for t in range(data.shape[0])]}
print(json.dumps(out))
