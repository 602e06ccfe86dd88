#pragma once

// Streaming 3x3x3 median (MeasureSettings::prefilter = median-3d): removes
// shot-noise spikes like the report's 3x3 median, but also across slices,
// without blurring edges. The window is clipped at the stack's borders (a
// median of 12, 18 or 8 values there, taking the upper middle one). Slice k
// is finished once slices k-1, k and k+1 are present; a slice is dropped once
// both its neighbours are finished.

#include <vector>

#include "filters/stack_filter.hpp"

namespace pinhole::processing::filters {

class SliceMedian3D final : public StackFilter {
 public:
  SliceMedian3D(int width, int height, int depth);

  // Copies the input as floats (a median reads each slice three times, each
  // time at every offset): the caller's samples are released at once.
  std::vector<int> add(int k, double z_um, SliceInput input) override;
  using StackFilter::add;
  std::vector<float> take(int k) override;
  double variance_x_um2() const override { return 0; }
  double variance_y_um2() const override { return 0; }
  double variance_z_um2(int) const override { return 0; }
  std::size_t slices_held() const override;

 private:
  struct Slice {
    bool present = false, finished = false, taken = false;
    std::vector<float> input;  // until both neighbours are finished
    std::vector<float> done;   // until taken
  };
  bool ready(int k) const;
  void finish(int k);
  void drop_unneeded(int k);

  int width_, height_, depth_;
  std::vector<Slice> slices_;
};

}  // namespace pinhole::processing::filters
