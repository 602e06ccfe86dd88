"""Reads the OME-XML of a stack with tifffile and prints JSON:

  problems   what an OME 2016-06 schema check would refuse in the parts pinhole
             writes: element order (OME, Instrument, Image, Channel, MapAnnotation),
             ID patterns, duplicate IDs, references that do not resolve or point at
             the wrong kind of element, enumerations and number formats
  detectors  each Detector as tifffile.xml2dict sees it, with "annotation": the
             key/value pairs of the MapAnnotation it refers to
  objectives each Objective as xml2dict sees it
  stage      the key/value pairs of the Instrument's MapAnnotation
  images     per Image: InstrumentRef, ObjectiveSettings, and per channel its
             DetectorSettings (xml2dict)

--rewrite OUT: writes the same pages and the same OME-XML into a new TIFF with
tifffile and adds "rewrite": whether tifffile reads it as OME with the same
Instrument and channel settings (a round trip through another writer).

Usage: /usr/bin/python3 check_ome_instrument.py STACK [--rewrite OUT]"""
import argparse
import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import tifffile

NS = "http://www.openmicroscopy.org/Schemas/OME/2016-06"

# The schema's sequences (xsd:sequence), for the elements pinhole writes.
ORDER = {
    "OME": ["Rights", "Project", "Dataset", "Folder", "Experiment", "Plate", "Screen", "Experimenter",
            "ExperimenterGroup", "Instrument", "Image", "StructuredAnnotations", "ROI"],
    "Instrument": ["Microscope", "Laser", "Arc", "Filament", "LightEmittingDiode", "GenericExcitationSource",
                   "Detector", "Objective", "FilterSet", "Filter", "Dichroic", "AnnotationRef"],
    "Image": ["AcquisitionDate", "ExperimenterRef", "Description", "ExperimentRef", "ExperimenterGroupRef",
              "InstrumentRef", "ObjectiveSettings", "ImagingEnvironment", "StageLabel", "Pixels", "ROIRef",
              "MicrobeamManipulationRef", "AnnotationRef"],
    "Pixels": ["Channel", "BinData", "TiffData", "MetadataOnly", "Plane"],
    "Channel": ["LightSourceSettings", "DetectorSettings", "FilterSetRef", "AnnotationRef", "LightPath"],
    "Detector": ["AnnotationRef"],
    "Objective": ["AnnotationRef"],
    "MapAnnotation": ["Description", "AnnotationRef", "Value"],
}
ID_KIND = {"Instrument": "Instrument", "Detector": "Detector", "Objective": "Objective", "Image": "Image",
           "Pixels": "Pixels", "Channel": "Channel", "MapAnnotation": "Annotation"}
ENUMS = {
    ("Detector", "Type"): {"CCD", "IntensifiedCCD", "AnalogVideo", "PMT", "Photodiode", "Spectroscopy",
                           "LifetimeImaging", "CorrelationSpectroscopy", "FTIR", "EMCCD", "APD", "CMOS", "EBCCD",
                           "Other"},
    ("Objective", "Immersion"): {"Oil", "Water", "WaterDipping", "Air", "Multi", "Glycerol", "Other"},
    ("Objective", "Correction"): {"UV", "PlanApo", "PlanFluor", "SuperFluor", "VioletCorrected", "Achro",
                                  "Achromat", "Fluor", "Fl", "Fluar", "Neofluar", "Fluotar", "Apo", "PlanNeofluar",
                                  "Other"},
}
FLOATS = {"Detector": ["Gain", "Offset", "Voltage", "Zoom", "AmplificationGain"],
          "DetectorSettings": ["Gain", "Offset", "Voltage", "Zoom", "ReadOutRate"],
          "Objective": ["LensNA", "NominalMagnification", "CalibratedMagnification", "WorkingDistance"]}
# Attributes each element may have (ManufacturerSpec for devices).
SPEC = {"Manufacturer", "Model", "SerialNumber", "LotNumber"}
ATTRS = {"Instrument": {"ID"},
         "Detector": SPEC | {"ID", "Type"} | set(FLOATS["Detector"]) | {"VoltageUnit"},
         "Objective": SPEC | {"ID", "Correction", "Immersion", "Iris", "WorkingDistanceUnit"} | set(FLOATS["Objective"]),
         "DetectorSettings": {"ID", "Binning", "Integration", "VoltageUnit", "ReadOutRateUnit"} | set(FLOATS["DetectorSettings"]),
         "ObjectiveSettings": {"ID", "CorrectionCollar", "Medium", "RefractiveIndex"},
         "InstrumentRef": {"ID"}, "AnnotationRef": {"ID"}, "MapAnnotation": {"ID", "Namespace", "Annotator"}}
# Which kind of element each reference must point at.
REF_TARGET = {"InstrumentRef": "Instrument", "ObjectiveSettings": "Objective", "DetectorSettings": "Detector",
              "AnnotationRef": "MapAnnotation"}
FLOAT_RE = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")


def local(tag):
    return tag.split("}", 1)[1] if "}" in tag else tag


def check(root):
    problems = []
    if root.tag != "{%s}OME" % NS:
        problems.append("root is %s, not OME 2016-06" % root.tag)
    ids = {}
    for el in root.iter():
        name = local(el.tag)
        if el.tag.startswith("{") and not el.tag.startswith("{%s}" % NS):
            problems.append("%s is in namespace %s" % (name, el.tag))
        if name in ORDER:
            order = ORDER[name]
            positions = [order.index(local(c.tag)) if local(c.tag) in order else -1 for c in el]
            for c, p in zip(el, positions):
                if p < 0:
                    problems.append("%s may not contain %s" % (name, local(c.tag)))
            known = [p for p in positions if p >= 0]
            if known != sorted(known):
                problems.append("%s children out of schema order: %s" % (name, [local(c.tag) for c in el]))
        if name in ATTRS:
            for a in el.attrib:
                if a not in ATTRS[name]:
                    problems.append("%s has no attribute %s" % (name, a))
        if name in ID_KIND and "ID" in el.attrib:
            i = el.get("ID")
            if not re.match(r"^(urn:lsid:([\w\-\.]+\.[\w\-\.]+)+:%s:\S+)|(%s:\S+)$" % (ID_KIND[name], ID_KIND[name]), i):
                problems.append("%s ID %r does not match the %sID pattern" % (name, i, ID_KIND[name]))
            if i in ids:
                problems.append("ID %r is used twice" % i)
            ids[i] = name
        elif name in ID_KIND:
            problems.append("%s has no ID" % name)
        for (element, attr), values in ENUMS.items():
            if name == element and attr in el.attrib and el.get(attr) not in values:
                problems.append("%s %s=%r is not in the schema's list" % (name, attr, el.get(attr)))
        for attr in FLOATS.get(name, []):
            if attr in el.attrib and not FLOAT_RE.match(el.get(attr)):
                problems.append("%s %s=%r is not an xsd:float" % (name, attr, el.get(attr)))
        if name == "MapAnnotation":
            value = el.find("{%s}Value" % NS)
            if value is None:
                problems.append("MapAnnotation %s has no Value" % el.get("ID"))
            else:
                for m in value:
                    if local(m.tag) != "M" or "K" not in m.attrib:
                        problems.append("MapAnnotation %s: %s is not an M with a K" % (el.get("ID"), local(m.tag)))
    for el in root.iter():
        name = local(el.tag)
        if name in REF_TARGET:
            target = ids.get(el.get("ID"))
            if target != REF_TARGET[name]:
                problems.append("%s ID=%r points at %s, not a %s" % (name, el.get("ID"), target, REF_TARGET[name]))
    return problems


def as_list(x):
    return [] if x is None else x if isinstance(x, list) else [x]


def map_pairs(root, annotation_id):
    for m in root.iter("{%s}MapAnnotation" % NS):
        if m.get("ID") == annotation_id:
            return {kv.get("K"): kv.text or "" for kv in m.find("{%s}Value" % NS)}
    return None


def summary(xml):
    root = ET.fromstring(xml)
    ome = tifffile.xml2dict(xml)["OME"]
    instrument = as_list(ome.get("Instrument"))
    out = {"problems": check(root), "detectors": [], "objectives": [], "stage": None, "images": []}
    for inst in instrument:
        for d in as_list(inst.get("Detector")):
            ref = as_list(d.get("AnnotationRef"))
            d = {k: v for k, v in d.items() if k != "AnnotationRef"}
            d["annotation"] = map_pairs(root, ref[0]["ID"]) if ref else None
            out["detectors"].append(d)
        out["objectives"] += [dict(o) for o in as_list(inst.get("Objective"))]
        ref = as_list(inst.get("AnnotationRef"))
        if ref:
            out["stage"] = map_pairs(root, ref[0]["ID"])
    for image in as_list(ome.get("Image")):
        channels = as_list(image["Pixels"].get("Channel"))
        out["images"].append({
            "name": image.get("Name"),
            "instrument_ref": (image.get("InstrumentRef") or {}).get("ID"),
            "objective_settings": (image.get("ObjectiveSettings") or {}).get("ID"),
            "channels": [{"name": c.get("Name"), "detector_settings": c.get("DetectorSettings")} for c in channels],
        })
    return out


parser = argparse.ArgumentParser()
parser.add_argument("stack")
parser.add_argument("--rewrite")
args = parser.parse_args()

with tifffile.TiffFile(args.stack) as tif:
    xml = tif.ome_metadata
    result = {"is_ome": tif.is_ome}
    pages = np.stack([p.asarray() for p in tif.pages]) if args.rewrite else None
result.update(summary(xml))
if args.rewrite:
    # Another writer's TIFF with the same OME-XML: tifffile lays out the pages itself.
    # As bytes: tifffile refuses non-ASCII str (µm), and the XML is UTF-8 as pinhole writes it.
    tifffile.imwrite(args.rewrite, pages, description=xml.encode("utf-8"), metadata=None, ome=False,
                     photometric="minisblack")
    with tifffile.TiffFile(args.rewrite) as tif:
        again = summary(tif.ome_metadata)
        result["rewrite"] = {
            "is_ome": tif.is_ome,
            "same_instrument": all(again[k] == result[k] for k in ("detectors", "objectives", "stage", "images")),
            "shape": list(tif.series[0].shape),
        }
print(json.dumps(result))
