// Encoded by OpenCV's imencode at its own settings (zlib level 1, the SUB
// filter), which every frame of the live preview passes through: much faster
// than libpng's simplified API at its defaults, and no larger
// (tests/bench/frame_png_bench).
#include "pinhole/acquisition/daemon/frame_png.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

namespace pinhole::acquisition::daemon {

namespace {
std::vector<std::uint8_t> eight_bit_view(const drivers::Frame& frame) {
  const std::size_t n = std::size_t{frame.width} * frame.height;
  if (frame.pixels.size() < frame.expected_bytes())
    throw std::runtime_error("frame holds fewer bytes than its size says");
  if (frame.format == drivers::PixelFormat::Mono8)
    return {frame.pixels.begin(), frame.pixels.begin() + n};
  std::vector<std::uint16_t> values(n);
  std::memcpy(values.data(), frame.pixels.data(), n * 2);
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  const double low = n ? *lo : 0, span = n ? std::max(1, *hi - *lo) : 1;
  std::vector<std::uint8_t> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = static_cast<std::uint8_t>((values[i] - low) * 255.0 / span + 0.5);
  return out;
}
}  // namespace

std::string encode_frame_png(const drivers::Frame& frame) {
  std::vector<std::uint8_t> grey = eight_bit_view(frame);
  if (frame.width == 0 || frame.height == 0)
    throw std::runtime_error("PNG encoding failed: the frame is empty");
  const cv::Mat image(static_cast<int>(frame.height), static_cast<int>(frame.width), CV_8UC1,
                      grey.data());
  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", image, png)) throw std::runtime_error("PNG encoding failed");
  } catch (const cv::Exception& e) {
    throw std::runtime_error(fmt::format("PNG encoding failed: {}", e.what()));
  }
  return std::string(png.begin(), png.end());
}

}  // namespace pinhole::acquisition::daemon
