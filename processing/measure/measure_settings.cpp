#include "pinhole/processing/measure_settings.hpp"

#include <sstream>

namespace pinhole::processing {

std::string_view to_string(VertexMode mode) {
  return mode == VertexMode::Exact ? "exact" : "midpoint";
}

std::string_view to_string(AmbiguityMode mode) {
  switch (mode) {
    case AmbiguityMode::LargerVolume:
      return "larger-volume";
    case AmbiguityMode::SmallerVolume:
      return "smaller-volume";
    case AmbiguityMode::Asymptotic:
      break;
  }
  return "asymptotic";
}

std::optional<VertexMode> parse_vertex_mode(std::string_view text) {
  if (text == "exact") return VertexMode::Exact;
  if (text == "midpoint") return VertexMode::Midpoint;
  return std::nullopt;
}

std::optional<AmbiguityMode> parse_ambiguity_mode(std::string_view text) {
  if (text == "asymptotic") return AmbiguityMode::Asymptotic;
  if (text == "larger-volume") return AmbiguityMode::LargerVolume;
  if (text == "smaller-volume") return AmbiguityMode::SmallerVolume;
  return std::nullopt;
}

std::ostream& operator<<(std::ostream& os, VertexMode mode) { return os << to_string(mode); }
std::ostream& operator<<(std::ostream& os, AmbiguityMode mode) { return os << to_string(mode); }

std::ostream& operator<<(std::ostream& os, const MeasureSettings& s) {
  os << "MeasureSettings{iso ";
  if (s.iso) {
    os << *s.iso;
  } else {
    os << "auto";
  }
  os << ", vertices " << s.vertices << ", ambiguity " << s.ambiguity;
  os << ", prefilter " << s.prefilter;
  if (s.prefilter == Prefilter::Gaussian3D) {
    os << " (" << s.gaussian_sigma_um[0] << ", " << s.gaussian_sigma_um[1] << ", "
       << s.gaussian_sigma_um[2] << ") um";
  }
  os << ", min_object "
     << s.min_object_um3 << " um3, axial_scale " << s.axial_scale;
  if (s.auto_iso_stride != 1) os << ", auto_iso_stride " << s.auto_iso_stride;
  if (s.threads != 1) os << ", threads " << s.threads;
  if (s.blur_sigma_um) {
    os << ", blur_sigma (" << (*s.blur_sigma_um)[0] << ", " << (*s.blur_sigma_um)[1] << ", "
       << (*s.blur_sigma_um)[2] << ") um";
  }
  return os << "}";
}

std::string to_string(const MeasureSettings& s) {
  std::ostringstream os;
  os << s;
  return os.str();
}

}  // namespace pinhole::processing
