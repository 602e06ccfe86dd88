#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "measure/slice_mask.hpp"
#include "measure/slice_samples.hpp"
#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::processing::mc {

// Connected components of one padded slice, for in-pixels (objects) and
// out-pixels (background) alike. In-pixels are joined to their 4-neighbours
// and across a 2x2 block exactly when that block, as a cube face, is ambiguous
// and its decision joins the in-corners; out-pixels across the blocks whose
// decision separates them. Both slabs next to the slice see the same faces, so
// the 2-D labels agree with the mesh of either slab.
//
// Stored as runs: each padded row is a sequence of maximal runs of one class,
// out, in, out, ..., out (the ring makes every row begin and end out), and
// union-find works on runs, not pixels. Labels are numbered in raster order of
// their first pixel.
struct SliceLabels {
  struct Run {
    std::int32_t begin = 0;  // padded x; the run ends where the row's next run begins
    std::int32_t label = 0;
  };
  int padded_width = 0, padded_height = 0;
  std::vector<std::int32_t> row_begin;  // padded_height + 1 offsets into runs
  std::vector<Run> runs;
  std::vector<std::uint8_t> is_in;    // per label
  std::vector<std::uint64_t> voxels;  // per label: pixels of the real (unpadded) slice
  std::vector<std::uint8_t> edge;     // per label: touches the padding ring
  int count = 0;

  int run_end(int run, int y) const {
    return run + 1 < row_begin[y + 1] ? runs[run + 1].begin : padded_width;
  }
  // Row y is one run: out, the outer background (label 0; its first run
  // holds the ring's column 0, as every row's does).
  bool background_row(int y) const { return row_begin[y + 1] - row_begin[y] == 1; }
  // The run of row y holding padded pixel x.
  int run_at(int x, int y) const;
  int label_at(int x, int y) const { return runs[run_at(x, y)].label; }
  // label_at() for lookups that move little between calls (the polygoniser's,
  // in raster order: x grows along a row, stepping back a pixel at most):
  // each row walks its runs from the last one found instead of searching.
  class Cursor {
   public:
    explicit Cursor(const SliceLabels& labels) : labels_(&labels) {}
    int label_at(int x, int y) {
      if (y != y_) y_ = y, run_ = labels_->row_begin[y];
      while (x < labels_->runs[run_].begin) --run_;
      while (x >= labels_->run_end(run_, y)) ++run_;
      return labels_->runs[run_].label;
    }

   private:
    const SliceLabels* labels_;
    int y_ = -1, run_ = 0;
  };
  std::size_t storage_bytes() const {
    return row_begin.capacity() * sizeof(std::int32_t) + runs.capacity() * sizeof(Run) +
           is_in.capacity() + voxels.capacity() * sizeof(std::uint64_t) + edge.capacity();
  }
};

// Labels mask (values give the ambiguous blocks' decisions); reuses out's storage.
void label_slice(const SliceMask& mask, const SliceSamples& values, double iso, AmbiguityMode mode,
                 SliceLabels& out);

}  // namespace pinhole::processing::mc
