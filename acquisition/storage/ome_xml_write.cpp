// Builds OME-XML with pugixml so names and descriptions are escaped correctly.

#include <fmt/format.h>
#include <pugixml.hpp>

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

void append_image(pugi::xml_node ome, const OmeImage& image, int image_index, bool with_annotation) {
  auto node = ome.append_child("Image");
  set(node, "ID", fmt::format("Image:{}", image_index));
  set(node, "Name", image.name);
  if (image.acquisition_date) node.append_child("AcquisitionDate").text().set(image.acquisition_date->c_str());
  if (image.description) node.append_child("Description").text().set(image.description->c_str());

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

  const bool annotated = !doc.annotations.empty();
  for (std::size_t i = 0; i < doc.images.size(); ++i)
    append_image(ome, doc.images[i], static_cast<int>(i), annotated && i == 0);

  if (annotated) {
    auto map = ome.append_child("StructuredAnnotations").append_child("MapAnnotation");
    set(map, "ID", "Annotation:0");
    set(map, "Namespace", std::string(kPinholeNamespace));
    auto value = map.append_child("Value");
    for (const auto& [key, text] : doc.annotations) {
      auto m = value.append_child("M");
      set(m, "K", key);
      m.text().set(text.c_str());
    }
  }

  std::ostringstream out;
  xml.save(out, "  ", pugi::format_default, pugi::encoding_utf8);
  return out.str();
}

}  // namespace pinhole::acquisition::detail
