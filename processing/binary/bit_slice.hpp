#pragma once

#include <cstdint>
#include <vector>

#include "pinhole/processing/slice.hpp"

namespace pinhole::processing::binary {

// One slice's in-voxels twice over: as bit rows, for counting crossings a
// word at a time, and as runs, for labelling and for finding the object of a
// crossing's in-voxel. Outside the slice (x < 0, x >= width, any row outside
// [0, height)) everything is out.
struct BitSlice {
  struct Run {
    std::int32_t begin = 0, end = 0;  // x in [begin, end)
    std::int32_t label = 0;
  };
  // Voxel x of a row is bit x + kFrontBits of the row's words: the first word
  // is all out, so that steps of up to 64 voxels to the left read zeros.
  static constexpr int kFrontBits = 64;

  int width = 0, height = 0;
  int words = 0;                        // per row, with a zero word after the row's last
  std::vector<std::uint64_t> bits;      // height x words
  std::vector<std::int32_t> row_begin;  // height + 1 offsets into runs
  std::vector<Run> runs;

  // An empty slice (every voxel out) of this size.
  void reset(int width_px, int height_px);
  bool row_empty(int y) const { return y < 0 || y >= height || row_begin[y] == row_begin[y + 1]; }
};

// Fills out with the voxels of slice whose value >= threshold (labels unset).
void classify(const SliceView& slice, std::uint32_t threshold, BitSlice& out);

}  // namespace pinhole::processing::binary
