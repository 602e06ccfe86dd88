#pragma once

// Streaming 3-D Gaussian smoothing of a z-stack whose slices arrive in any
// order (MeasureSettings::prefilter = gaussian-3d).
//
// Separable: each slice is blurred in x and y as it arrives; slice k is then
// finished as the weighted sum of the laterally blurred slices j within
// 3 sigma_z of it, weights exp(-(z_j - z_k)^2 / (2 sigma_z^2)) from the exact
// z positions (non-uniform z is fine), renormalised over the slices that
// exist (so the stack's first and last slices use a one-sided window). Slice
// k is ready as soon as every slice of its window is present - known once a
// present slice lies beyond 3 sigma_z on each side, or the stack ends - and
// is finished when taken, so the result does not depend on the arrival
// order, and a laterally blurred slice is dropped once every slice that
// needs it is finished: memory is the window (a few slices), not the stack.
//
// The window is held as 16-bit fixed point, each slice with its own
// power-of-two scale that puts its largest value in the top bit (a step of
// max / 32768 to max / 65536: 0.004-0.008 grey levels for 8-bit data), not as
// floats: half the memory, and the z pass, which streams the whole window per
// finished slice, reads half the bytes.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "filters/stack_filter.hpp"

namespace pinhole::processing::filters {

class SliceSmoother final : public StackFilter {
 public:
  // sigma in um (x, y, z); sigma_z is applied to the z given to add().
  SliceSmoother(int width, int height, int depth, double pixel_x_um, double pixel_y_um,
                std::array<double, 3> sigma_um);

  // Adds slice k (values row-major, width x height). Returns the slices whose
  // windows this completed, in increasing order; take() finishes each one and
  // hands it over, once.
  std::vector<int> add(int k, double z_um, std::vector<float> values) override;
  std::vector<float> take(int k) override;

  // Variance (um^2) the filter adds along x, y (the discrete kernels, exact)
  // and z at slice k (once finished; depends on the local z spacing).
  double variance_x_um2() const override { return variance_x_; }
  double variance_y_um2() const override { return variance_y_; }
  double variance_z_um2(int k) const override;  // after take(k): refused before
  std::size_t slices_held() const override;  // laterally blurred slices in memory
  // The lateral kernels (normalised weights, in pixels).
  std::vector<double> kernel_x() const { return normalised(kernel_x_); }
  std::vector<double> kernel_y() const { return normalised(kernel_y_); }

 private:
  struct Slice {
    bool present = false;
    bool ready = false;     // every slice of its window is present
    bool finished = false;  // taken: its window no longer needs to be held for it
    double z = 0;
    std::vector<std::uint16_t> lateral;  // blurred in x and y, times scale; dropped when no longer needed
    double scale = 1;                     // a power of two
    std::vector<float> done;     // being finished by take()
    double variance_z = 0;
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
  void finish(int k, const std::array<int, 2>& w);
  void drop_unneeded(int k);
  void blur_laterally(float* slice);
  void keep_lateral(Slice& s, const std::vector<float>& blurred);

  int width_, height_, depth_;
  double reach_z_;  // 3 sigma_z
  double sigma_z_;
  std::vector<float> kernel_x_, kernel_y_;
  std::vector<float> ring_, row_acc_;  // blur_laterally()'s rows
  std::vector<const float*> ring_row_pointers_;
  std::vector<double> z_weights_;      // finish()'s, kept to reuse their storage
  std::vector<const std::uint16_t*> z_sources_;
  std::vector<float> z_factors_;
  double variance_x_ = 0, variance_y_ = 0;
  std::vector<Slice> slices_;
  static constexpr std::size_t kSpareLateral = 2;
  std::vector<std::vector<std::uint16_t>> spare_lateral_;  // dropped window slices, for reuse
};

}  // namespace pinhole::processing::filters
