#pragma once

#include <cstdint>

namespace pinhole::processing::mc {

// Read access to one slice's samples in *padded* coordinates: padded pixel
// (x, y) is real pixel (x - 1, y - 1); the one-pixel ring around the slice,
// and a virtual slice (no data) as a whole, read as the background value pad.
// The samples stay in the type they arrived in (8-bit, 16-bit or, after a
// 3-D prefilter, float): converting every voxel to float would cost a pass
// over four times the data, for the few voxels next to the surface that are
// ever read.
struct SliceSamples {
  enum class Type : std::uint8_t { U8, U16, F32 };

  const void* data = nullptr;  // width x height, row-major, tightly packed; null = virtual
  Type type = Type::U8;
  int width = 0, height = 0;  // real (unpadded) size
  double pad = 0;             // below the iso, so the ring is always out

  bool is_virtual() const { return data == nullptr; }

  double at(int px, int py) const {
    const int x = px - 1, y = py - 1;
    if (!data || x < 0 || y < 0 || x >= width || y >= height) return pad;
    const long i = long(y) * width + x;
    switch (type) {
      case Type::U8:
        return static_cast<const std::uint8_t*>(data)[i];
      case Type::U16:
        return static_cast<const std::uint16_t*>(data)[i];
      case Type::F32:
        break;
    }
    return static_cast<const float*>(data)[i];
  }
};

}  // namespace pinhole::processing::mc
