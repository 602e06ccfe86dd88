#!/usr/bin/python3
"""Prints, as JSON, what tifffile sees in a TIFF: flags, series shapes, and the
OME-XML fields pinhole promises. With RAW_OUT, writes series 0 as raw native-
endian C-order bytes there, so the caller can compare every pixel.

usage: /usr/bin/python3 tifffile_inspect.py FILE [RAW_OUT]
"""
import json
import sys

import tifffile


def as_list(v):
    if v is None:
        return []
    return v if isinstance(v, list) else [v]


def main():
    path = sys.argv[1]
    out = {}
    with tifffile.TiffFile(path) as tf:
        out["is_ome"] = bool(tf.is_ome)
        out["is_imagej"] = bool(tf.is_imagej)
        out["is_bigtiff"] = bool(tf.is_bigtiff)
        out["pages"] = len(tf.pages)
        out["series"] = [{"shape": list(s.shape), "axes": s.axes, "dtype": str(s.dtype)} for s in tf.series]
        if tf.is_ome:
            ome = tifffile.xml2dict(tf.ome_metadata)["OME"]
            images = as_list(ome["Image"])
            out["image_names"] = [im.get("Name", "") for im in images]
            px = images[0]["Pixels"]
            keys = ["SizeX", "SizeY", "SizeZ", "SizeC", "SizeT", "Type", "DimensionOrder",
                    "PhysicalSizeX", "PhysicalSizeY", "PhysicalSizeZ",
                    "PhysicalSizeXUnit", "PhysicalSizeYUnit", "PhysicalSizeZUnit"]
            out["pixels"] = {k: px[k] for k in keys if k in px}
            out["channels"] = [{k: ch.get(k) for k in ("Name", "Fluor", "ExcitationWavelength",
                                                       "ExcitationWavelengthUnit", "EmissionWavelength",
                                                       "EmissionWavelengthUnit")}
                               for ch in as_list(px.get("Channel"))]
            planes = as_list(px.get("Plane"))
            out["planes"] = [{k: p.get(k) for k in ("TheZ", "TheC", "TheT", "PositionZ", "PositionZUnit",
                                                    "DeltaT", "ExposureTime")} for p in planes]
        if len(sys.argv) > 2:
            data = tf.series[0].asarray()
            out["raw_dtype"] = str(data.dtype)
            data.astype(data.dtype.newbyteorder("=")).tofile(sys.argv[2])
    print(json.dumps(out))


if __name__ == "__main__":
    main()
