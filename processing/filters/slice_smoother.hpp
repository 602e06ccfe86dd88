#pragma once

// Streaming 3-D Gaussian smoothing of a z-stack whose slices arrive in any
// order (MeasureSettings::prefilter = gaussian-3d).
//
// Separable, z first: slice k is the weighted sum of the input slices j
// within 3 sigma_z of it, weights exp(-(z_j - z_k)^2 / (2 sigma_z^2)) from
// the exact z positions (non-uniform z is fine), renormalised over the
// slices that exist (so the stack's first and last slices use a one-sided
// window), then blurred in x and y. Slice k is ready as soon as every slice
// of its window is present - known once a present slice lies beyond
// 3 sigma_z on each side, or the stack ends - and is finished when taken, so
// the result does not depend on the arrival order; an input slice is
// released once every slice that needs it is finished: memory is the window
// (a few slices), not the stack.
//
// The window is the input itself (SliceInput: the measurer's 8- or 16-bit
// slices, shared with the caller or its compact copy), read in place by the
// z pass, not a laterally blurred copy of each slice: nothing is held per
// window slice beyond what the measurer keeps anyway, and z first costs the
// same number of lateral blurs (one per finished slice). The blur is linear,
// so replaced samples (the clip restoration) enter as sparse corrections:
// a slice is the dense blur of its window's samples plus the blur of their
// sparse differences (value - sample), added after the lateral pass
// (add_blurred_deltas()). A caller that learns the replacements only later
// (the auto iso's clip restoration, once the level is known) takes the dense
// part as the slices come and adds the sparse part then: the same bits.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "filters/stack_filter.hpp"

namespace pinhole::processing::filters {

class SliceSmoother final : public StackFilter {
 public:
  // sigma in um (x, y, z); sigma_z is applied to the z given to add().
  SliceSmoother(int width, int height, int depth, double pixel_x_um, double pixel_y_um,
                std::array<double, 3> sigma_um);

  // Adds slice k (width x height samples). Returns the slices whose windows
  // this completed, in increasing order; take() finishes each one and hands
  // it over, once.
  std::vector<int> add(int k, double z_um, SliceInput input) override;
  using StackFilter::add;
  std::vector<float> take(int k) override;

  // Sparse differences of one input slice: (pixel y * width + x, value -
  // sample), pixels increasing.
  using Deltas = std::vector<std::pair<std::uint32_t, float>>;
  // Adds to out, slice k as take(k) gave it without them, the blur of the
  // deltas of the inputs in its window (deltas(j) for input j, null for
  // none): weighted as the z pass weighted those inputs, summed per pixel in
  // increasing j, then spread by the lateral kernels as the lateral pass
  // spreads a sample (renormalised at the borders alike). After take(k),
  // whose own replaced samples were added this way.
  void add_blurred_deltas(int k, const std::function<const Deltas*(int)>& deltas, float* out);
  // The rows (1) that add_blurred_deltas(k, deltas, ...) adds to.
  void rows_with_deltas(int k, const std::function<const Deltas*(int)>& deltas, std::vector<std::uint8_t>& rows) const;

  // Variance (um^2) the filter adds along x, y (the discrete kernels, exact)
  // and z at slice k (once finished; depends on the local z spacing).
  double variance_x_um2() const override { return variance_x_; }
  double variance_y_um2() const override { return variance_y_; }
  double variance_z_um2(int k) const override;  // after take(k): refused before
  std::size_t slices_held() const override;  // input slices not yet released
  // The lateral kernels (normalised weights, in pixels).
  std::vector<double> kernel_x() const { return normalised(kernel_x_); }
  std::vector<double> kernel_y() const { return normalised(kernel_y_); }

 private:
  struct Slice {
    bool present = false;
    bool ready = false;     // every slice of its window is present
    bool finished = false;  // taken: its window no longer needs to be held for it
    double z = 0;
    SliceInput input;       // until released
    double variance_z = 0;
    // Once finished: its window's first input and the z weights of the inputs.
    int window_first = 0;
    std::vector<float> z_factors;
  };
  // [first, last] slices within 3 sigma_z of slice k, if all are known.
  std::optional<std::array<int, 2>> window(int k) const;
  static std::vector<double> normalised(const std::vector<float>& k) {
    double sum = 0;
    for (float x : k) sum += x;
    std::vector<double> out;
    for (float x : k) out.push_back(x / sum);
    return out;
  }
  void finish(int k, const std::array<int, 2>& w, float* out);
  void release_unneeded(int k);
  void blur_laterally(float* slice);
  // 1 / the lateral kernel's sum over the taps inside the slice, per output
  // column (x) or row (y): what the lateral pass divides by.
  static std::vector<float> border_sums(const std::vector<float>& kernel, int n);

  int width_, height_, depth_;
  double reach_z_;  // 3 sigma_z
  double sigma_z_;
  std::vector<float> kernel_x_, kernel_y_;
  std::vector<float> ring_;  // blur_laterally()'s rows
  std::vector<const float*> ring_row_pointers_;
  std::vector<double> z_weights_;      // finish()'s, kept to reuse their storage
  std::vector<const SliceInput*> z_sources_;
  std::vector<float> z_factors_;
  std::vector<float> sum_x_, sum_y_;  // border_sums(), made on first use
  std::vector<std::pair<std::uint32_t, float>> delta_sum_;  // add_blurred_deltas()'s
  std::vector<Deltas> window_deltas_;  // finish()'s, from the inputs' replaced samples
  double variance_x_ = 0, variance_y_ = 0;
  std::vector<Slice> slices_;
};

}  // namespace pinhole::processing::filters
