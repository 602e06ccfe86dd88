#include "pinhole/acquisition/engine/frame_averaging.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace pinhole::acquisition {

void combine_frames(drivers::Frame& first, const std::vector<drivers::Frame>& rest, bool sum) {
  for (const drivers::Frame& f : rest) {
    if (f.width != first.width || f.height != first.height || f.format != first.format) {
      throw std::invalid_argument("frame averaging: the frames of one z differ in size or format");
    }
  }
  const std::size_t n = std::size_t{first.width} * first.height;
  const bool wide = first.format == drivers::PixelFormat::Mono16;
  const std::uint32_t max = wide ? 65535u : 255u;
  const auto count = static_cast<std::uint32_t>(rest.size() + 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t x = i % first.width, y = static_cast<std::uint32_t>(i / first.width);
    std::uint32_t total = first.value(x, y);
    for (const auto& f : rest) total += f.value(x, y);
    const std::uint32_t v = sum ? std::min(total, max) : (total + count / 2) / count;
    if (wide) {
      const auto v16 = static_cast<std::uint16_t>(v);
      std::memcpy(first.pixels.data() + 2 * i, &v16, 2);
    } else {
      first.pixels[i] = static_cast<std::uint8_t>(v);
    }
  }
}

}  // namespace pinhole::acquisition
