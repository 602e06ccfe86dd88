#include "pinhole/acquisition/daemon/frame_png.hpp"

#include <png.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

namespace pinhole::acquisition::daemon {

namespace {
std::vector<std::uint8_t> eight_bit_view(const drivers::Frame& frame) {
  const std::size_t n = std::size_t{frame.width} * frame.height;
  if (frame.pixels.size() < frame.expected_bytes()) throw std::runtime_error("frame holds fewer bytes than its size says");
  if (frame.format == drivers::PixelFormat::Mono8) return {frame.pixels.begin(), frame.pixels.begin() + n};
  std::vector<std::uint16_t> values(n);
  std::memcpy(values.data(), frame.pixels.data(), n * 2);
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  const double low = n ? *lo : 0, span = n ? std::max(1, *hi - *lo) : 1;
  std::vector<std::uint8_t> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>((values[i] - low) * 255.0 / span + 0.5);
  return out;
}
}  // namespace

std::string encode_frame_png(const drivers::Frame& frame) {
  const std::vector<std::uint8_t> grey = eight_bit_view(frame);
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = frame.width;
  image.height = frame.height;
  image.format = PNG_FORMAT_GRAY;
  png_alloc_size_t size = 0;
  // First call sizes the buffer, the second fills it (libpng's simplified API).
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, grey.data(), 0, nullptr)) {
    throw std::runtime_error(fmt::format("PNG encoding failed: {}", image.message));
  }
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&image, out.data(), &size, 0, grey.data(), 0, nullptr)) {
    throw std::runtime_error(fmt::format("PNG encoding failed: {}", image.message));
  }
  out.resize(size);
  png_image_free(&image);
  return out;
}

}  // namespace pinhole::acquisition::daemon
