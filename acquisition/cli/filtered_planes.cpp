#include "filtered_planes.hpp"

namespace pinhole::cli {

drivers::Frame FilteredPlanes::read(int z) const {
  drivers::Frame plane = corrected_ ? corrected_->read(z) : reader_.read_plane(channel_, z);
  if (!op_) return plane;
  const processing::SliceView view{static_cast<int>(plane.width), static_cast<int>(plane.height),
                                   plane.format == drivers::PixelFormat::Mono16 ? 16 : 8,
                                   plane.pixels.data(), 0};
  std::vector<std::uint8_t> filtered(plane.pixels.size());
  processing::apply_local_operator(*op_, view, filtered.data());
  plane.pixels = std::move(filtered);
  return plane;
}

}  // namespace pinhole::cli
