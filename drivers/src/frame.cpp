#include "pinhole/drivers/frame.hpp"

#include <cstring>

namespace pinhole::drivers {

std::size_t bytes_per_pixel(PixelFormat format) { return format == PixelFormat::Mono16 ? 2 : 1; }

std::string_view to_string(PixelFormat format) {
  return format == PixelFormat::Mono16 ? "Mono16" : "Mono8";
}

std::uint16_t Frame::value(std::uint32_t x, std::uint32_t y) const {
  const std::size_t i = std::size_t{y} * width + x;
  if (format == PixelFormat::Mono8) return pixels[i];
  std::uint16_t v;
  std::memcpy(&v, pixels.data() + 2 * i, 2);
  return v;
}

}  // namespace pinhole::drivers
