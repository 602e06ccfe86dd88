"""Re-writes a pinhole OME-TIFF with tifffile, the way another program would:
same pixels, physical sizes and per-plane PositionZ, but tifffile's own layout
and OME-XML. Usage: rewrite_with_tifffile.py IN.ome.tif OUT.ome.tif"""
import sys
import xml.etree.ElementTree as ET

import tifffile

src, dst = sys.argv[1], sys.argv[2]
with tifffile.TiffFile(src) as tif:
    data = tif.series[0].asarray()
    ome = ET.fromstring(tif.ome_metadata)
ns = {"ome": ome.tag.split("}")[0].strip("{")}
pixels = ome.find("ome:Image/ome:Pixels", ns)
planes = sorted(pixels.findall("ome:Plane", ns), key=lambda p: (int(p.get("TheC")), int(p.get("TheZ"))))
position_z = [float(p.get("PositionZ")) for p in planes]
names = [c.get("Name") for c in pixels.findall("ome:Channel", ns)]
axes = "ZYX" if data.ndim == 3 else "CZYX"
tifffile.imwrite(
    dst,
    data,
    metadata={
        "axes": axes,
        "PhysicalSizeX": float(pixels.get("PhysicalSizeX")),
        "PhysicalSizeY": float(pixels.get("PhysicalSizeY")),
        "PhysicalSizeZ": float(pixels.get("PhysicalSizeZ")),
        "Channel": {"Name": names},
        "Plane": {"PositionZ": position_z, "PositionZUnit": ["µm"] * len(position_z)},
    },
)
