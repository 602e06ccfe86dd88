"""Prints what tifffile sees in a stack as JSON: shape, axes, OME sizes,
physical sizes, channel names and per-plane PositionZ in file order."""
import json
import sys
import xml.etree.ElementTree as ET

import tifffile

with tifffile.TiffFile(sys.argv[1]) as tif:
    series = tif.series[0]
    out = {"is_ome": tif.is_ome, "shape": list(series.shape), "axes": series.axes,
           "dtype": str(series.dtype)}
    ome = ET.fromstring(tif.ome_metadata)
    ns = {"ome": ome.tag.split("}")[0].strip("{")}
    pixels = ome.find("ome:Image/ome:Pixels", ns)
    for key in ("SizeX", "SizeY", "SizeZ", "SizeC", "DimensionOrder", "PhysicalSizeX",
                "PhysicalSizeY", "PhysicalSizeZ", "PhysicalSizeXUnit", "PhysicalSizeZUnit"):
        out[key] = pixels.get(key)
    out["channels"] = [{k: c.get(k) for k in ("Name", "Fluor", "ExcitationWavelength", "EmissionWavelength")}
                       for c in pixels.findall("ome:Channel", ns)]
    planes = pixels.findall("ome:Plane", ns)
    order = sorted(planes, key=lambda p: (int(p.get("TheC")), int(p.get("TheZ"))))
    out["position_z"] = [float(p.get("PositionZ")) for p in order]
    out["position_z_unit"] = sorted({p.get("PositionZUnit") for p in planes})
    # z order as readers see it: mean intensity of each plane of series 0 in index order
    out["plane_means"] = [float(p.mean()) for p in series.asarray().reshape(-1, *series.shape[-2:])]
print(json.dumps(out))
