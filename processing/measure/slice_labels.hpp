#pragma once

#include <cstdint>
#include <vector>

#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::processing::mc {

// Connected components of one padded slice, for in-pixels (objects) and
// out-pixels (background) alike. In-pixels are joined to their 4-neighbours
// and across a 2x2 block exactly when that block, as a cube face, is ambiguous
// and its decision joins the in-corners; out-pixels across the blocks whose
// decision separates them. Both slabs next to the slice see the same faces, so
// the 2-D labels agree with the mesh of either slab.
struct SliceLabels {
  std::vector<std::int32_t> label;    // per padded pixel, 0..count-1 in raster order
  std::vector<std::uint8_t> is_in;    // per label
  std::vector<std::uint64_t> voxels;  // per label: pixels of the real (unpadded) slice
  std::vector<std::uint8_t> edge;     // per label: touches the padding ring
  int count = 0;
};

SliceLabels label_slice(const float* values, const std::uint8_t* in, int padded_width,
                        int padded_height, double iso, AmbiguityMode mode);

}  // namespace pinhole::processing::mc
