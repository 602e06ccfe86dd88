#include "pinhole/acquisition/storage/stack_layout.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>
#include <stdexcept>

namespace pinhole::acquisition {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("stack layout: " + message);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

void validate(const StackLayout& layout) {
  require(layout.width > 0 && layout.height > 0,
          fmt::format("width and height must be > 0 (got {} x {})", layout.width, layout.height));
  require(layout.size_z >= 1, fmt::format("size_z must be >= 1 (got {})", layout.size_z));
  require(layout.size_c >= 1, fmt::format("size_c must be >= 1 (got {})", layout.size_c));
  require(layout.channels.size() == static_cast<std::size_t>(layout.size_c),
          fmt::format("size_c is {} but {} channels are described", layout.size_c, layout.channels.size()));
  require(positive(layout.pixel_x_um), fmt::format("pixel_x_um must be > 0 (got {})", layout.pixel_x_um));
  require(positive(layout.pixel_y_um), fmt::format("pixel_y_um must be > 0 (got {})", layout.pixel_y_um));
  require(positive(layout.step_z_um), fmt::format("step_z_um must be > 0 (got {})", layout.step_z_um));
  std::set<std::string> names;
  for (std::size_t c = 0; c < layout.channels.size(); ++c) {
    const StackChannel& ch = layout.channels[c];
    require(!ch.name.empty(), fmt::format("channel {} has no name", c));
    require(names.insert(ch.name).second, fmt::format("channel name \"{}\" is used twice", ch.name));
    require(!ch.excitation_nm || positive(*ch.excitation_nm),
            fmt::format("channel \"{}\": excitation_nm must be > 0", ch.name));
    require(!ch.emission_nm || positive(*ch.emission_nm), fmt::format("channel \"{}\": emission_nm must be > 0", ch.name));
  }
}

}  // namespace pinhole::acquisition
