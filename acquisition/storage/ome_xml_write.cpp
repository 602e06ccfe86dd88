// Builds OME-XML with pugixml so names and descriptions are escaped correctly.

#include <fmt/format.h>
#include <pugixml.hpp>

#include <algorithm>
#include <bit>
#include <sstream>

#include "ome_xml.hpp"

namespace pinhole::acquisition::detail {
namespace {

constexpr const char* kMicrometre = "\u00B5m";
constexpr const char* kMicrosecond = "\u00B5s";

void set(pugi::xml_node node, const char* name, const std::string& value) {
  node.append_attribute(name).set_value(value.c_str());
}
void set(pugi::xml_node node, const char* name, double value) {
  set(node, name, fmt::format("{}", value));
}
void set(pugi::xml_node node, const char* name, std::int64_t value) {
  set(node, name, fmt::format("{}", value));
}

constexpr const char* kInstrumentId = "Instrument:0";
std::string detector_id(int i) { return fmt::format("Detector:0:{}", i); }
std::string objective_id(int i) { return fmt::format("Objective:0:{}", i); }
std::string detector_annotation_id(int i) { return fmt::format("Annotation:Detector:0:{}", i); }
constexpr const char* kInstrumentAnnotationId = "Annotation:Instrument:0";
std::string channel_annotation_id(int image, std::size_t c) { return fmt::format("Annotation:Channel:{}:{}", image, c); }

void set_spec(pugi::xml_node node, const OmeManufacturerSpec& spec) {
  if (!spec.manufacturer.empty()) set(node, "Manufacturer", spec.manufacturer);
  if (!spec.model.empty()) set(node, "Model", spec.model);
  if (!spec.serial_number.empty()) set(node, "SerialNumber", spec.serial_number);
}

// The schema's order inside Instrument: Microscope, light sources, Detector,
// Objective, FilterSet, Filter, Dichroic, AnnotationRef.
void append_instrument(pugi::xml_node ome, const OmeInstrument& instrument) {
  auto node = ome.append_child("Instrument");
  set(node, "ID", kInstrumentId);
  for (std::size_t i = 0; i < instrument.detectors.size(); ++i) {
    const OmeDetector& d = instrument.detectors[i];
    auto detector = node.append_child("Detector");
    set_spec(detector, d.spec);
    set(detector, "ID", detector_id(static_cast<int>(i)));
    if (!d.type.empty()) set(detector, "Type", d.type);
    if (!d.annotation.empty()) set(detector.append_child("AnnotationRef"), "ID", detector_annotation_id(static_cast<int>(i)));
  }
  for (std::size_t i = 0; i < instrument.objectives.size(); ++i) {
    const OmeObjective& o = instrument.objectives[i];
    auto objective = node.append_child("Objective");
    set_spec(objective, o.spec);
    set(objective, "ID", objective_id(static_cast<int>(i)));
    if (!o.correction.empty()) set(objective, "Correction", o.correction);
    if (!o.immersion.empty()) set(objective, "Immersion", o.immersion);
    if (o.lens_na) set(objective, "LensNA", *o.lens_na);
    if (o.nominal_magnification) set(objective, "NominalMagnification", *o.nominal_magnification);
  }
  if (!instrument.annotation.empty()) set(node.append_child("AnnotationRef"), "ID", kInstrumentAnnotationId);
}

void append_map_annotation(pugi::xml_node annotations, const std::string& id, std::string_view name_space,
                           const OmeKeyValues& pairs) {
  auto map = annotations.append_child("MapAnnotation");
  set(map, "ID", id);
  set(map, "Namespace", std::string(name_space));
  auto value = map.append_child("Value");
  for (const auto& [key, text] : pairs) {
    auto m = value.append_child("M");
    set(m, "K", key);
    m.text().set(text.c_str());
  }
}

void append_image(pugi::xml_node ome, const OmeImage& image, int image_index, bool with_annotation,
                  const OmeInstrument* instrument) {
  auto node = ome.append_child("Image");
  set(node, "ID", fmt::format("Image:{}", image_index));
  set(node, "Name", image.name);
  if (image.acquisition_date) node.append_child("AcquisitionDate").text().set(image.acquisition_date->c_str());
  if (image.description) node.append_child("Description").text().set(image.description->c_str());
  if (instrument) {
    set(node.append_child("InstrumentRef"), "ID", kInstrumentId);
    if (image.objective && *image.objective >= 0 &&
        static_cast<std::size_t>(*image.objective) < instrument->objectives.size()) {
      set(node.append_child("ObjectiveSettings"), "ID", objective_id(*image.objective));
    }
  }

  auto pixels = node.append_child("Pixels");
  set(pixels, "ID", fmt::format("Pixels:{}", image_index));
  set(pixels, "DimensionOrder", image.dimension_order);
  set(pixels, "Type", image.pixel_type);
  set(pixels, "SizeX", std::int64_t{image.size_x});
  set(pixels, "SizeY", std::int64_t{image.size_y});
  set(pixels, "SizeZ", std::int64_t{image.size_z});
  set(pixels, "SizeC", std::int64_t{image.size_c});
  set(pixels, "SizeT", std::int64_t{1});
  const std::pair<const char*, const std::optional<double>*> sizes[] = {
      {"PhysicalSizeX", &image.physical_x_um},
      {"PhysicalSizeY", &image.physical_y_um},
      {"PhysicalSizeZ", &image.physical_z_um}};
  for (auto [attr, value] : sizes) {
    if (!*value) continue;
    set(pixels, attr, **value);
    set(pixels, (std::string(attr) + "Unit").c_str(), kMicrometre);
  }
  set(pixels, "BigEndian", std::endian::native == std::endian::big ? "true" : "false");
  set(pixels, "Interleaved", "false");

  for (std::size_t c = 0; c < image.channels.size(); ++c) {
    const OmeChannel& ch = image.channels[c];
    auto channel = pixels.append_child("Channel");
    set(channel, "ID", fmt::format("Channel:{}:{}", image_index, c));
    set(channel, "Name", ch.name);
    set(channel, "SamplesPerPixel", std::int64_t{1});
    if (ch.excitation_nm) {
      set(channel, "ExcitationWavelength", *ch.excitation_nm);
      set(channel, "ExcitationWavelengthUnit", "nm");
    }
    if (ch.emission_nm) {
      set(channel, "EmissionWavelength", *ch.emission_nm);
      set(channel, "EmissionWavelengthUnit", "nm");
    }
    if (!ch.fluor.empty()) set(channel, "Fluor", ch.fluor);
    if (instrument && ch.detector_settings && ch.detector_settings->detector >= 0 &&
        static_cast<std::size_t>(ch.detector_settings->detector) < instrument->detectors.size()) {
      const OmeDetectorSettings& ds = *ch.detector_settings;
      auto settings = channel.append_child("DetectorSettings");
      set(settings, "ID", detector_id(ds.detector));
      if (ds.offset) set(settings, "Offset", *ds.offset);
      if (ds.gain) set(settings, "Gain", *ds.gain);
    }
    // After DetectorSettings and before LightPath, as the schema orders a Channel's children.
    if (!ch.measurement.empty()) set(channel.append_child("AnnotationRef"), "ID", channel_annotation_id(image_index, c));
  }
  // The schema wants every TiffData before the first Plane.
  for (const OmePlane& plane : image.planes) {
    auto td = pixels.append_child("TiffData");
    set(td, "IFD", std::int64_t{plane.ifd});
    set(td, "FirstZ", std::int64_t{plane.the_z});
    set(td, "FirstC", std::int64_t{plane.the_c});
    set(td, "FirstT", std::int64_t{0});
    set(td, "PlaneCount", std::int64_t{1});
  }
  for (const OmePlane& plane : image.planes) {
    auto p = pixels.append_child("Plane");
    set(p, "TheZ", std::int64_t{plane.the_z});
    set(p, "TheC", std::int64_t{plane.the_c});
    set(p, "TheT", std::int64_t{0});
    if (plane.delta_t_s) {
      set(p, "DeltaT", *plane.delta_t_s);
      set(p, "DeltaTUnit", "s");
    }
    if (plane.exposure_us) {
      set(p, "ExposureTime", *plane.exposure_us);
      set(p, "ExposureTimeUnit", kMicrosecond);
    }
    if (plane.position_z_um) {
      set(p, "PositionZ", *plane.position_z_um);
      set(p, "PositionZUnit", kMicrometre);
    }
  }
  if (with_annotation) set(node.append_child("AnnotationRef"), "ID", "Annotation:0");
}

}  // namespace

std::string to_ome_xml(const OmeDocument& doc) {
  pugi::xml_document xml;
  auto decl = xml.append_child(pugi::node_declaration);
  set(decl, "version", "1.0");
  set(decl, "encoding", "UTF-8");

  auto ome = xml.append_child("OME");
  set(ome, "xmlns", "http://www.openmicroscopy.org/Schemas/OME/2016-06");
  set(ome, "xmlns:xsi", "http://www.w3.org/2001/XMLSchema-instance");
  set(ome, "xsi:schemaLocation",
      "http://www.openmicroscopy.org/Schemas/OME/2016-06 "
      "http://www.openmicroscopy.org/Schemas/OME/2016-06/ome.xsd");
  set(ome, "Creator", doc.creator);

  const OmeInstrument* instrument = doc.instrument && !doc.instrument->empty() ? &*doc.instrument : nullptr;
  if (instrument) append_instrument(ome, *instrument);
  const bool annotated = !doc.annotations.empty();
  for (std::size_t i = 0; i < doc.images.size(); ++i)
    append_image(ome, doc.images[i], static_cast<int>(i), annotated && i == 0, instrument);

  const bool channel_annotations = std::any_of(doc.images.begin(), doc.images.end(), [](const OmeImage& image) {
    return std::any_of(image.channels.begin(), image.channels.end(),
                       [](const OmeChannel& c) { return !c.measurement.empty(); });
  });
  const bool device_annotations =
      instrument && (!instrument->annotation.empty() ||
                     std::any_of(instrument->detectors.begin(), instrument->detectors.end(),
                                 [](const OmeDetector& d) { return !d.annotation.empty(); }));
  if (annotated || device_annotations || channel_annotations) {
    auto annotations = ome.append_child("StructuredAnnotations");
    if (annotated) append_map_annotation(annotations, "Annotation:0", kPinholeNamespace, doc.annotations);
    for (std::size_t i = 0; i < doc.images.size(); ++i) {
      const auto& channels = doc.images[i].channels;
      for (std::size_t c = 0; c < channels.size(); ++c) {
        if (channels[c].measurement.empty()) continue;
        append_map_annotation(annotations, channel_annotation_id(static_cast<int>(i), c), kMeasurementNamespace,
                              channels[c].measurement);
      }
    }
    if (instrument) {
      for (std::size_t i = 0; i < instrument->detectors.size(); ++i) {
        const OmeKeyValues& pairs = instrument->detectors[i].annotation;
        if (!pairs.empty()) {
          append_map_annotation(annotations, detector_annotation_id(static_cast<int>(i)), kPinholeDeviceNamespace, pairs);
        }
      }
      if (!instrument->annotation.empty()) {
        append_map_annotation(annotations, kInstrumentAnnotationId, kPinholeDeviceNamespace, instrument->annotation);
      }
    }
  }

  std::ostringstream out;
  xml.save(out, "  ", pugi::format_default, pugi::encoding_utf8);
  return out.str();
}

}  // namespace pinhole::acquisition::detail
