#pragma once

// The stack as the PSF estimate reads it: the raw samples through their
// views, and a Gaussian-smoothed copy that locates the boundaries. The
// smoothed field is the normalised kernel sum
//   s(p) = sum_j w(p - x_j) v_j / sum_j w(p - x_j),
// w a separable Gaussian truncated at 4 sigma, x_j the voxel centres (z from
// each slice's own position, so non-uniform z is fine). On the grid it is
// the copy; anywhere else local() gives it with its exact gradient and
// Hessian, so normals and curvatures carry no finite-difference bias.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/slice.hpp"

namespace pinhole::processing::psf {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<std::array<double, 3>, 3>;

class RawStack {
 public:
  // Throws std::invalid_argument when the slices are not a stack of the grid.
  RawStack(const Grid& grid, std::span<const SliceView> slices, std::span<const double> z_um);
  int width() const { return width_; }
  int height() const { return height_; }
  int depth() const { return depth_; }
  int bits() const { return bits_; }
  double top() const { return bits_ == 8 ? 255.0 : 65535.0; }
  double pixel(int axis) const { return axis == 0 ? px_ : py_; }  // x, y
  const std::vector<double>& z_um() const { return z_; }
  // Position of index i along axis (um).
  double position(int axis, int i) const {
    return axis == 2 ? z_[std::size_t(i)] : i * pixel(axis);
  }
  int extent(int axis) const { return axis == 0 ? width_ : axis == 1 ? height_ : depth_; }
  double at(int x, int y, int z) const {
    const unsigned char* row = base_[std::size_t(z)] + std::size_t(y) * stride_[std::size_t(z)];
    return bits_ == 8 ? double(row[x]) : double(reinterpret_cast<const std::uint16_t*>(row)[x]);
  }

 private:
  int width_, height_, depth_, bits_;
  double px_, py_;
  std::vector<double> z_;
  std::vector<const unsigned char*> base_;
  std::vector<std::size_t> stride_;
};

class SmoothedStack {
 public:
  SmoothedStack(const RawStack& raw, const Vec3& sigma_um);
  float at(int x, int y, int z) const {
    return values_[(std::size_t(z) * raw_.height() + y) * raw_.width() + x];
  }
  struct Local {
    double value = 0;
    Vec3 gradient{};  // per um
    Mat3 hessian{};   // per um^2
  };
  // s and its derivatives at p (um). The kernel must lie within the stack
  // (reaches()), else the one-sided sums are returned as they are.
  Local local(const Vec3& p_um) const;
  // The same without the samples of one grid line: the line along `axis`
  // through voxel v (the field a profile along that line is placed in, so
  // that the line's own noise does not move its placement).
  Local local_without_line(const Vec3& p_um, int axis, const std::array<int, 3>& v) const;
  // Whether the kernel around p lies wholly within the stack along every axis.
  bool reaches(const Vec3& p_um) const;
  const Vec3& sigma_um() const { return sigma_; }
  // Variance of the smoothing kernel along each axis (um^2), as sampled and
  // truncated (z at the mean slice spacing).
  const Vec3& kernel_variance_um2() const { return kernel_variance_; }
  // Var(s) / var(v) for white noise of variance var(v), away from the borders.
  double noise_gain() const { return noise_gain_; }
  // Along one axis at node i: the normalised weight of the node itself, and
  // the sum of the squared normalised weights.
  double self_weight(int axis, int i) const;
  double weight_gain(int axis, int i) const;
  // The raw samples of the line along `axis` through voxel v smoothed along
  // that axis alone, at v: what that line alone adds to s there, divided by
  // the other two axes' self weights.
  double line_smoothed(int axis, const std::array<int, 3>& v) const;

 private:
  Local evaluate(const Vec3& p_um, int line_axis, const std::array<int, 3>& line) const;
  const RawStack& raw_;
  Vec3 sigma_;
  Vec3 kernel_variance_{};
  double noise_gain_ = 1;
  std::vector<float> values_;
};

}  // namespace pinhole::processing::psf
