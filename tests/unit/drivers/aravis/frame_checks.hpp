#pragma once
// The Aravis fake camera's test pattern: pixel (x, y) of frame f is
// (x + y + f) % 255 (times a gain/exposure factor of 1 at 10 ms and GainRaw 0),
// whatever the ROI offset; in Mono16 that value is the high byte (the low
// byte varies with the level). A frame is intact when every pixel follows it.
#include <string>

#include <fmt/format.h>

#include "pinhole/drivers/frame.hpp"

namespace pinhole::test {

inline std::string pattern_problem(const drivers::Frame& f) {
  if (f.pixels.size() != f.expected_bytes()) {
    return fmt::format("{} bytes for {}x{}", f.pixels.size(), f.width, f.height);
  }
  const bool wide = f.format == drivers::PixelFormat::Mono16;
  auto level = [&](std::uint32_t x, std::uint32_t y) -> unsigned { return wide ? f.value(x, y) >> 8 : f.value(x, y); };
  const unsigned base = level(0, 0);
  for (std::uint32_t y = 0; y < f.height; ++y) {
    for (std::uint32_t x = 0; x < f.width; ++x) {
      const unsigned want = (base + x + y) % 255;
      const unsigned v = f.value(x, y);
      if (level(x, y) != want) {
        return fmt::format("pixel ({}, {}) = {}, pattern says {}", x, y, v, wide ? want * 256 : want);
      }
    }
  }
  return "";
}

}  // namespace pinhole::test
