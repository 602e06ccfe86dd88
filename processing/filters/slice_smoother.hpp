#pragma once

// Streaming 3-D Gaussian smoothing of a z-stack whose slices arrive in any
// order (MeasureSettings::prefilter = gaussian-3d).
//
// Separable: each slice is blurred in x and y as it arrives; slice k is then
// finished as the weighted sum of the laterally blurred slices j within
// 3 sigma_z of it, weights exp(-(z_j - z_k)^2 / (2 sigma_z^2)) from the exact
// z positions (non-uniform z is fine), renormalised over the slices that
// exist (so the stack's first and last slices use a one-sided window). Slice
// k is finished as soon as every slice of its window is present - known once
// a present slice lies beyond 3 sigma_z on each side, or the stack ends - so
// the result does not depend on the arrival order, and a laterally blurred
// slice is dropped once every slice that needs it is finished: memory is the
// window (a few slices), not the stack.

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "filters/stack_filter.hpp"

namespace pinhole::processing::filters {

class SliceSmoother final : public StackFilter {
 public:
  // sigma in um (x, y, z); sigma_z is applied to the z given to add().
  SliceSmoother(int width, int height, int depth, double pixel_x_um, double pixel_y_um,
                std::array<double, 3> sigma_um);

  // Adds slice k (values row-major, width x height). Returns the slices that
  // this completed, in increasing order; take() hands each one over once.
  std::vector<int> add(int k, double z_um, std::vector<float> values) override;
  std::vector<float> take(int k) override;

  // Variance (um^2) the filter adds along x, y (the discrete kernels, exact)
  // and z at slice k (once finished; depends on the local z spacing).
  double variance_x_um2() const override { return variance_x_; }
  double variance_y_um2() const override { return variance_y_; }
  double variance_z_um2(int k) const override { return slices_[k].variance_z; }
  std::size_t slices_held() const override;  // laterally blurred slices in memory
  // The lateral kernels (normalised weights, in pixels).
  std::vector<double> kernel_x() const { return normalised(kernel_x_); }
  std::vector<double> kernel_y() const { return normalised(kernel_y_); }

 private:
  struct Slice {
    bool present = false, finished = false, taken = false;
    double z = 0;
    std::vector<float> lateral;  // blurred in x and y; dropped when no longer needed
    std::vector<float> done;     // finished, until taken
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

  int width_, height_, depth_;
  double reach_z_;  // 3 sigma_z
  double sigma_z_;
  std::vector<float> kernel_x_, kernel_y_;
  double variance_x_ = 0, variance_y_ = 0;
  std::vector<Slice> slices_;
};

}  // namespace pinhole::processing::filters
