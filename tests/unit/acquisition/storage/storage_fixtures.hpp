#pragma once
// Test helpers for storage: layouts, frames with a pattern that differs in
// every pixel, plane and channel, and acquisition orders as the engine makes them.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/stack_layout.hpp"
#include "pinhole/drivers/frame.hpp"

namespace pinhole::acquisition::test {

using drivers::PixelFormat;

inline StackLayout make_layout(std::uint32_t w, std::uint32_t h, PixelFormat f, int z, int c) {
  StackLayout L;
  L.width = w;
  L.height = h;
  L.format = f;
  L.size_z = z;
  L.size_c = c;
  L.pixel_x_um = 0.1946;
  L.pixel_y_um = 0.1946;
  L.step_z_um = 0.25;
  const StackChannel known[] = {{"green", "CMFDA", 492.0, 517.0}, {"red", "Texas Red", 596.0, 615.0},
                                {"blue", "DAPI", 358.0, 461.0}};
  for (int i = 0; i < c; ++i) L.channels.push_back(known[i % 3]);
  for (int i = 3; i < c; ++i) L.channels[static_cast<std::size_t>(i)].name += std::to_string(i);
  L.image_name = "test stack";
  return L;
}

// Distinct in x, y, z and c; uses the high byte of 16-bit samples.
inline std::uint16_t pattern(std::uint32_t x, std::uint32_t y, int z, int c, PixelFormat f) {
  const std::uint32_t v = x * 131u + y * 257u + static_cast<std::uint32_t>(z) * 1031u + static_cast<std::uint32_t>(c) * 4099u + 7u;
  return f == PixelFormat::Mono16 ? static_cast<std::uint16_t>(v & 0xFFFFu) : static_cast<std::uint16_t>((x + 3 * y + 7 * z + 50 * c) & 0xFFu);
}

inline drivers::Frame make_frame(const StackLayout& L, int z, int c) {
  drivers::Frame f;
  f.width = L.width;
  f.height = L.height;
  f.format = L.format;
  f.pixels.resize(f.expected_bytes());
  for (std::uint32_t y = 0; y < L.height; ++y)
    for (std::uint32_t x = 0; x < L.width; ++x) {
      const std::uint16_t v = pattern(x, y, z, c, L.format);
      const std::size_t i = std::size_t{y} * L.width + x;
      if (L.format == PixelFormat::Mono8) f.pixels[i] = static_cast<std::uint8_t>(v);
      else std::memcpy(f.pixels.data() + 2 * i, &v, 2);
    }
  f.meta.channel = L.channels[static_cast<std::size_t>(c)].name;
  f.meta.channel_index = c;
  f.meta.grid_index = z;
  f.meta.z_commanded_um = 10.0 + z * L.step_z_um;
  f.meta.z_readback_um = 10.0 + z * L.step_z_um + 0.001 * ((z % 3) - 1);  // read-back jitter
  f.meta.scan_time_s = 0.5 * z + 0.1 * c;
  f.meta.exposure_us = 1000.0 + c;
  return f;
}

// Plane order of a scan: passes interleave grid indices (pass p takes p, p+passes, ...);
// frame-sequential takes every channel at each z, stack-sequential a whole pass per channel.
inline std::vector<PlaneIndex> acquisition_order(int size_z, int size_c, int passes, bool frame_sequential) {
  std::vector<PlaneIndex> order;
  if (frame_sequential) {
    for (int p = 0; p < passes; ++p)
      for (int z = p; z < size_z; z += passes)
        for (int c = 0; c < size_c; ++c) order.push_back({z, c});
  } else {
    for (int c = 0; c < size_c; ++c)
      for (int p = 0; p < passes; ++p)
        for (int z = p; z < size_z; z += passes) order.push_back({z, c});
  }
  return order;
}

// Checks every pixel; reports only the first mismatch.
inline void expect_pattern(const drivers::Frame& f, int z, int c) {
  for (std::uint32_t y = 0; y < f.height; ++y)
    for (std::uint32_t x = 0; x < f.width; ++x)
      if (f.value(x, y) != pattern(x, y, z, c, f.format)) {
        ADD_FAILURE() << "plane z=" << z << " c=" << c << " pixel (" << x << "," << y << ") is " << f.value(x, y)
                      << ", expected " << pattern(x, y, z, c, f.format);
        return;
      }
}

}  // namespace pinhole::acquisition::test
