#include "pinhole/processing/prefilter.hpp"

namespace pinhole::processing {

std::string_view to_string(Prefilter f) {
  switch (f) {
    case Prefilter::Median2D:
      return "median-2d";
    case Prefilter::Gaussian3D:
      return "gaussian-3d";
    case Prefilter::Median3D:
      return "median-3d";
    case Prefilter::None:
      break;
  }
  return "none";
}

std::optional<Prefilter> parse_prefilter(std::string_view text) {
  if (text == "none") return Prefilter::None;
  if (text == "median-2d") return Prefilter::Median2D;
  if (text == "gaussian-3d") return Prefilter::Gaussian3D;
  if (text == "median-3d") return Prefilter::Median3D;
  return std::nullopt;
}

std::ostream& operator<<(std::ostream& os, Prefilter f) { return os << to_string(f); }

}  // namespace pinhole::processing
