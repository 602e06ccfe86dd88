// The channel metadata of an OME Image beyond names and planes: the
// measurement settings pinhole recorded (a MapAnnotation each Channel refers
// to), and the optics (the Objective, ObjectiveSettings, each Channel's
// wavelengths and pinhole) for an estimate of the PSF.

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <string>

#include "length_units.hpp"
#include "ome_xml_nodes.hpp"

namespace pinhole::acquisition::detail {
namespace {

// A positive number, or nothing; what cannot be read is noted, not thrown:
// the optics are optional, and another writer's odd value must not make the
// stack unreadable.
std::optional<double> positive_attr(pugi::xml_node node, const char* name,
                                    std::vector<std::string>& unreadable) {
  const auto a = node.attribute(name);
  if (!a) return std::nullopt;
  const char* text = a.value();
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v) || v <= 0.0) {
    unreadable.push_back(
        fmt::format("{} {}=\"{}\" is not a positive number", local_name(node.name()), name, text));
    return std::nullopt;
  }
  return v;
}

// A length attribute in µm, honouring NAME+"Unit" (the schema's default when absent).
std::optional<double> length_um(pugi::xml_node node, const char* name,
                                std::string_view default_unit,
                                std::vector<std::string>& unreadable) {
  const auto value = positive_attr(node, name, unreadable);
  if (!value) return std::nullopt;
  const std::string unit_attr = std::string(name) + "Unit";
  const auto u = node.attribute(unit_attr.c_str());
  const std::string_view unit = u ? std::string_view(u.value()) : default_unit;
  const auto scale = micrometres_per(unit);
  if (!scale) {
    unreadable.push_back(
        fmt::format("{} {}=\"{}\" is not a length unit", local_name(node.name()), unit_attr, unit));
    return std::nullopt;
  }
  return *value * *scale;
}

pugi::xml_node element_with_id(pugi::xml_node parent, std::string_view name, std::string_view id) {
  pugi::xml_node found;
  for_each_child(parent, name, [&](pugi::xml_node n) {
    if (!found && std::string_view(n.attribute("ID").value()) == id) found = n;
  });
  return found;
}

// The objective the image names in ObjectiveSettings, or its instrument's only
// one: OME links an image to an objective in no other way.
pugi::xml_node objective_of(pugi::xml_node ome, pugi::xml_node image) {
  const auto ref = child(image, "InstrumentRef");
  if (!ref) return {};
  const auto instrument = element_with_id(ome, "Instrument", ref.attribute("ID").value());
  if (!instrument) return {};
  if (const auto settings = child(image, "ObjectiveSettings"))
    return element_with_id(instrument, "Objective", settings.attribute("ID").value());
  pugi::xml_node only;
  int count = 0;
  for_each_child(instrument, "Objective", [&](pugi::xml_node o) {
    only = o;
    ++count;
  });
  return count == 1 ? only : pugi::xml_node{};
}

// What the objective and its settings say, shared by every channel of the image.
ChannelOptics objective_optics(pugi::xml_node ome, pugi::xml_node image) {
  ChannelOptics optics;
  if (const auto objective = objective_of(ome, image)) {
    optics.lens_na = positive_attr(objective, "LensNA", optics.unreadable);
    optics.magnification = positive_attr(objective, "CalibratedMagnification", optics.unreadable);
    if (!optics.magnification)
      optics.magnification = positive_attr(objective, "NominalMagnification", optics.unreadable);
    optics.immersion = objective.attribute("Immersion").value();
  }
  if (const auto settings = child(image, "ObjectiveSettings")) {
    optics.refractive_index = positive_attr(settings, "RefractiveIndex", optics.unreadable);
    if (const auto medium = settings.attribute("Medium")) optics.immersion = medium.value();
  }
  return optics;
}

// The pinhole-namespace measurement annotations of the document, by ID.
std::map<std::string, pugi::xml_node, std::less<>> measurement_annotations(pugi::xml_node ome) {
  std::map<std::string, pugi::xml_node, std::less<>> by_id;
  if (const auto annotations = child(ome, "StructuredAnnotations")) {
    for_each_child(annotations, "MapAnnotation", [&](pugi::xml_node map) {
      if (std::string_view(map.attribute("Namespace").value()) == kMeasurementNamespace)
        by_id.emplace(map.attribute("ID").value(), map);
    });
  }
  return by_id;
}

}  // namespace

void parse_channel_metadata(pugi::xml_node ome, pugi::xml_node image, ParsedOme& out) {
  const auto size_c = static_cast<std::size_t>(out.size_c);
  const ChannelOptics shared = objective_optics(ome, image);
  const auto annotations = measurement_annotations(ome);
  out.channel_measurement.assign(size_c, std::nullopt);
  out.channel_optics.assign(size_c, shared);
  std::size_t c = 0;
  for_each_child(child(image, "Pixels"), "Channel", [&](pugi::xml_node channel) {
    if (c >= size_c) return;
    ChannelOptics& optics = out.channel_optics[c];
    if (const auto nm = length_um(channel, "ExcitationWavelength", "nm", optics.unreadable))
      optics.excitation_nm = *nm * 1e3;
    if (const auto nm = length_um(channel, "EmissionWavelength", "nm", optics.unreadable))
      optics.emission_nm = *nm * 1e3;
    optics.pinhole_diameter_um = length_um(channel, "PinholeSize", "\u00B5m", optics.unreadable);
    optics.acquisition_mode = channel.attribute("AcquisitionMode").value();
    int found = 0;
    for_each_child(channel, "AnnotationRef", [&](pugi::xml_node ref) {
      const auto it = annotations.find(std::string_view(ref.attribute("ID").value()));
      if (it == annotations.end()) return;
      if (++found > 1)
        bad(fmt::format("Channel {} refers to more than one MapAnnotation of namespace {}",
                        channel.attribute("ID").value(), kMeasurementNamespace));
      KeyValues pairs;
      for_each_child(child(it->second, "Value"), "M", [&](pugi::xml_node m) {
        pairs.emplace_back(m.attribute("K").value(), m.text().get());
      });
      out.channel_measurement[c] = std::move(pairs);
    });
    ++c;
  });
}

}  // namespace pinhole::acquisition::detail
