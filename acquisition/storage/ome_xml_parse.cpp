// Reads the first Image of an OME-XML document with pugixml (ome_xml_nodes.hpp).

#include <fmt/format.h>
#include <pugixml.hpp>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "length_units.hpp"
#include "ome_xml.hpp"
#include "ome_xml_nodes.hpp"

namespace pinhole::acquisition::detail {
namespace {

// Integer attribute; `fallback` when absent, error when present but malformed.
long long int_attr(pugi::xml_node node, const char* name, std::optional<long long> fallback,
                   long long min_value = 0) {
  auto a = node.attribute(name);
  if (!a) {
    if (!fallback) bad(fmt::format("{} has no {} attribute", local_name(node.name()), name));
    return *fallback;
  }
  std::string_view text(a.value());
  long long v = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || v < min_value)
    bad(fmt::format("{} {}=\"{}\" is not an integer >= {}", local_name(node.name()), name, text, min_value));
  return v;
}

std::optional<double> double_attr(pugi::xml_node node, const char* name) {
  auto a = node.attribute(name);
  if (!a) return std::nullopt;
  const char* text = a.value();
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v))
    bad(fmt::format("{} {}=\"{}\" is not a number", local_name(node.name()), name, text));
  return v;
}

// A length attribute in µm, honouring NAME+"Unit"; `default_unit` is the
// schema default (µm for PhysicalSize*, "reference frame" for Position*).
std::optional<double> length_um(pugi::xml_node node, const char* name, std::string_view default_unit) {
  const auto value = double_attr(node, name);
  if (!value) return std::nullopt;
  const std::string unit_attr = std::string(name) + "Unit";
  auto u = node.attribute(unit_attr.c_str());
  const std::string_view unit = u ? std::string_view(u.value()) : default_unit;
  const auto scale = micrometres_per(unit);
  if (!scale) return std::nullopt;
  return *value * *scale;
}

std::string file_name_of(std::string_view path) {
  const auto slash = path.find_last_of("/\\");
  return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

}  // namespace

bool looks_like_ome_xml(std::string_view description) {
  const auto start = description.find_first_not_of(" \t\r\n");
  if (start == std::string_view::npos || description[start] != '<') return false;
  return description.find("OME") != std::string_view::npos;
}

ParsedOme parse_ome_xml(std::string_view xml, std::string_view file_name) {
  pugi::xml_document doc;
  const auto result = doc.load_buffer(xml.data(), xml.size());
  if (!result) bad(fmt::format("not well-formed XML ({} at byte {})", result.description(), result.offset));

  auto ome = doc.document_element();
  if (local_name(ome.name()) != "OME") bad(fmt::format("root element is <{}>, not <OME>", ome.name()));
  auto image = child(ome, "Image");
  if (!image) bad("no Image element");
  auto pixels = child(image, "Pixels");
  if (!pixels) bad("Image has no Pixels element");

  ParsedOme out;
  constexpr long long kMaxSize = std::numeric_limits<int>::max();
  const auto size_attr = [&](const char* name) {
    const long long v = int_attr(pixels, name, std::nullopt, 1);
    if (v > kMaxSize) bad(fmt::format("Pixels {}={} is too large", name, v));
    return v;
  };
  out.size_x = static_cast<std::uint32_t>(size_attr("SizeX"));
  out.size_y = static_cast<std::uint32_t>(size_attr("SizeY"));
  out.size_z = static_cast<int>(size_attr("SizeZ"));
  out.size_c = static_cast<int>(size_attr("SizeC"));
  out.size_time = static_cast<int>(size_attr("SizeT"));
  out.pixel_type = pixels.attribute("Type").value();
  if (out.pixel_type.empty()) bad("Pixels has no Type attribute");

  const std::string order = pixels.attribute("DimensionOrder").value();
  static constexpr std::string_view kOrders[] = {"XYZCT", "XYZTC", "XYCZT", "XYCTZ", "XYTZC", "XYTCZ"};
  bool known_order = false;
  for (auto o : kOrders) known_order = known_order || order == o;
  if (!known_order) bad(fmt::format("DimensionOrder \"{}\" is not one of XYZCT, XYZTC, XYCZT, XYCTZ, XYTZC, XYTCZ", order));

  out.physical_x_um = length_um(pixels, "PhysicalSizeX", "\u00B5m");
  out.physical_y_um = length_um(pixels, "PhysicalSizeY", "\u00B5m");
  out.physical_z_um = length_um(pixels, "PhysicalSizeZ", "\u00B5m");

  // Channels: one element may stand for several samples; pinhole reads grey
  // planes only, so each Channel is one C index here.
  for_each_child(pixels, "Channel", [&](pugi::xml_node ch) { out.channel_names.emplace_back(ch.attribute("Name").value()); });
  out.channel_names.resize(static_cast<std::size_t>(out.size_c));

  const long long size_z = out.size_z, size_c = out.size_c, size_time = out.size_time;
  const long long total = size_z * size_c * size_time;
  if (total > (1LL << 31)) bad(fmt::format("{} planes is too many", total));
  // Stride of each dimension in the plane sequence the DimensionOrder defines.
  long long stride_z = 1, stride_c = 1, stride_t = 1;
  {
    long long s = 1;
    for (char d : order.substr(2)) {
      if (d == 'Z') { stride_z = s; s *= size_z; }
      if (d == 'C') { stride_c = s; s *= size_c; }
      if (d == 'T') { stride_t = s; s *= size_time; }
    }
  }
  const auto linear = [&](long long z, long long c, long long t) { return z * stride_z + c * stride_c + t * stride_t; };

  std::vector<std::optional<std::uint32_t>> ifd_by_linear(static_cast<std::size_t>(total));
  bool any_tiffdata = false;
  const std::string own_name = file_name_of(file_name);
  for_each_child(pixels, "TiffData", [&](pugi::xml_node td) {
    any_tiffdata = true;
    if (auto uuid = child(td, "UUID")) {
      auto fn = uuid.attribute("FileName");
      if (fn && file_name_of(fn.value()) != own_name)
        bad(fmt::format("TiffData refers to another file \"{}\" (multi-file OME-TIFF is not supported)", fn.value()));
    }
    const long long ifd = int_attr(td, "IFD", 0);
    const long long first_z = int_attr(td, "FirstZ", 0);
    const long long first_c = int_attr(td, "FirstC", 0);
    const long long first_t = int_attr(td, "FirstT", 0);
    if (first_z >= size_z || first_c >= size_c || first_t >= size_time)
      bad(fmt::format("TiffData FirstZ={} FirstC={} FirstT={} is outside SizeZ={} SizeC={} SizeT={}", first_z,
                      first_c, first_t, size_z, size_c, size_time));
    // The schema: PlaneCount defaults to 1 when IFD is given, else to all planes.
    const long long fallback_count = td.attribute("IFD") ? 1 : total;
    const long long count = int_attr(td, "PlaneCount", fallback_count, 1);
    const long long start = linear(first_z, first_c, first_t);
    if (start + count > total)
      bad(fmt::format("TiffData IFD={} PlaneCount={} runs past the {} planes of the image", ifd, count, total));
    if (ifd + count - 1 > std::numeric_limits<std::uint32_t>::max())
      bad(fmt::format("TiffData IFD={} is out of range", ifd));
    for (long long k = 0; k < count; ++k)
      ifd_by_linear[static_cast<std::size_t>(start + k)] = static_cast<std::uint32_t>(ifd + k);
  });
  if (!any_tiffdata) {
    // No mapping: planes are the IFDs in DimensionOrder, as tifffile and Bio-Formats assume.
    for (long long i = 0; i < total; ++i) ifd_by_linear[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(i);
  }

  const std::size_t planes_t0 = static_cast<std::size_t>(size_z * size_c);
  out.ifd_of_plane.resize(planes_t0);
  out.position_z_um.resize(planes_t0);
  for (long long c = 0; c < size_c; ++c)
    for (long long z = 0; z < size_z; ++z)
      out.ifd_of_plane[static_cast<std::size_t>(c * size_z + z)] = ifd_by_linear[static_cast<std::size_t>(linear(z, c, 0))];

  for_each_child(pixels, "Plane", [&](pugi::xml_node plane) {
    const long long z = int_attr(plane, "TheZ", std::nullopt);
    const long long c = int_attr(plane, "TheC", std::nullopt);
    const long long t = int_attr(plane, "TheT", std::nullopt);
    if (z >= size_z || c >= size_c || t >= size_time)
      bad(fmt::format("Plane TheZ={} TheC={} TheT={} is outside SizeZ={} SizeC={} SizeT={}", z, c, t, size_z,
                      size_c, size_time));
    if (t != 0) return;
    out.position_z_um[static_cast<std::size_t>(c * size_z + z)] = length_um(plane, "PositionZ", "reference frame");
  });

  if (auto annotations = child(ome, "StructuredAnnotations")) {
    for_each_child(annotations, "MapAnnotation", [&](pugi::xml_node map) {
      if (std::string_view(map.attribute("Namespace").value()) != kPinholeNamespace) return;
      for_each_child(child(map, "Value"), "M", [&](pugi::xml_node m) {
        out.pinhole_annotations.emplace_back(m.attribute("K").value(), m.text().get());
      });
    });
  }
  parse_channel_metadata(ome, image, out);
  return out;
}

}  // namespace pinhole::acquisition::detail
