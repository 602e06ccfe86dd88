#include "filters/slice_smoother.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pinhole::processing::filters {
namespace {

// Sampled Gaussian truncated at 3 sigma, normalised; sets its variance (in
// pixels^2: a sampled Gaussian of sigma ~ 1 pixel is not quite sigma^2).
std::vector<float> gaussian_kernel(double sigma_px, double& variance_px2) {
  variance_px2 = 0;
  if (!(sigma_px > 0)) return {1.0f};
  const int r = int(std::ceil(3 * sigma_px));
  std::vector<double> k(2 * r + 1);
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k[i + r] = std::exp(-0.5 * i * i / (sigma_px * sigma_px));
  std::vector<float> out(k.size());
  double fsum = 0;
  for (std::size_t i = 0; i < k.size(); ++i) fsum += out[i] = float(k[i] / sum);
  for (int i = -r; i <= r; ++i) variance_px2 += out[i + r] / fsum * i * i;
  return out;
}

// One pass along x or y, renormalised at the image border so a flat image
// stays flat. Each output sums kernel[j] * input[i + j] in increasing j, as a
// plain per-pixel loop would; the loops run across pixels innermost (a row at
// a time, y included), which the compiler vectorises, and the border weights
// are summed only where the kernel is cut.
void blur_line_pass(const std::vector<float>& kernel, const float* src, float* dst, int width,
                    int height, bool along_x) {
  const int r = int(kernel.size() / 2);
  float full_sum = 0;
  for (float k : kernel) full_sum += k;
  auto cut_sum = [&](int lo, int hi) {
    float wsum = 0;
    for (int j = lo; j <= hi; ++j) wsum += kernel[j + r];
    return wsum;
  };
  std::vector<float> acc(static_cast<std::size_t>(width));
  if (along_x) {
    for (int y = 0; y < height; ++y) {
      const float* s = src + std::size_t(y) * width;
      float* d = dst + std::size_t(y) * width;
      const int first = std::min(r, width), last = std::max(first, width - r);  // full kernel
      for (int i = first; i < last; ++i) acc[i] = 0;
      for (int j = -r; j <= r; ++j) {
        const float k = kernel[j + r];
        for (int i = first; i < last; ++i) acc[i] += k * s[i + j];
      }
      for (int i = first; i < last; ++i) d[i] = acc[i] / full_sum;
      for (int i = 0; i < width; ++i) {
        if (i == first) i = last;
        if (i >= width) break;
        const int lo = std::max(-r, -i), hi = std::min(r, width - 1 - i);
        float a = 0;
        for (int j = lo; j <= hi; ++j) a += kernel[j + r] * s[i + j];
        d[i] = a / cut_sum(lo, hi);
      }
    }
    return;
  }
  for (int y = 0; y < height; ++y) {
    const int lo = std::max(-r, -y), hi = std::min(r, height - 1 - y);
    std::fill(acc.begin(), acc.end(), 0.0f);
    for (int j = lo; j <= hi; ++j) {
      const float k = kernel[j + r];
      const float* s = src + std::size_t(y + j) * width;
      for (int x = 0; x < width; ++x) acc[x] += k * s[x];
    }
    const float wsum = lo == -r && hi == r ? full_sum : cut_sum(lo, hi);
    float* d = dst + std::size_t(y) * width;
    for (int x = 0; x < width; ++x) d[x] = acc[x] / wsum;
  }
}

}  // namespace

SliceSmoother::SliceSmoother(int width, int height, int depth, double pixel_x_um,
                             double pixel_y_um, std::array<double, 3> sigma_um)
    : width_(width), height_(height), depth_(depth), reach_z_(3 * sigma_um[2]),
      sigma_z_(sigma_um[2]), slices_(std::size_t(depth)) {
  double vx = 0, vy = 0;
  kernel_x_ = gaussian_kernel(sigma_um[0] / pixel_x_um, vx);
  kernel_y_ = gaussian_kernel(sigma_um[1] / pixel_y_um, vy);
  variance_x_ = vx * pixel_x_um * pixel_x_um;
  variance_y_ = vy * pixel_y_um * pixel_y_um;
}

std::optional<std::array<int, 2>> SliceSmoother::window(int k) const {
  std::array<int, 2> w{k, k};
  for (int dir : {-1, 1}) {
    for (int j = k + dir;; j += dir) {
      if (j < 0 || j >= depth_) break;
      if (!slices_[j].present) return std::nullopt;
      if (std::abs(slices_[j].z - slices_[k].z) > reach_z_) break;
      w[dir > 0] = j;
    }
  }
  return w;
}

void SliceSmoother::finish(int k, const std::array<int, 2>& w) {
  Slice& s = slices_[k];
  const std::size_t n = std::size_t(width_) * height_;
  s.done = buffer(n);
  std::vector<double> weight;
  double wsum = 0;
  for (int j = w[0]; j <= w[1]; ++j) {
    const double d = slices_[j].z - s.z;
    weight.push_back(sigma_z_ > 0 ? std::exp(-0.5 * d * d / (sigma_z_ * sigma_z_)) : 1.0);
    wsum += weight.back();
  }
  double mean = 0, second = 0;
  for (int j = w[0]; j <= w[1]; ++j) {
    const double f = weight[j - w[0]] / wsum;
    const double d = slices_[j].z - s.z;
    mean += f * d;
    second += f * d * d;
    const float fw = float(f);
    const float* src = slices_[j].lateral.data();
    float* dst = s.done.data();
    // The first term is stored, not added to 0: the same bits (the samples are >= 0).
    if (j == w[0]) {
      for (std::size_t p = 0; p < n; ++p) dst[p] = fw * src[p];
    } else {
      for (std::size_t p = 0; p < n; ++p) dst[p] += fw * src[p];
    }
  }
  s.variance_z = second - mean * mean;
  s.finished = true;
}

void SliceSmoother::drop_unneeded(int i) {
  Slice& s = slices_[i];
  if (s.lateral.empty()) return;
  const auto w = window(i);
  if (!w) return;
  for (int k = (*w)[0]; k <= (*w)[1]; ++k) {
    if (!slices_[k].finished) return;
  }
  recycle(s.lateral);
}

std::vector<int> SliceSmoother::add(int k, double z_um, std::vector<float> values) {
  if (k < 0 || k >= depth_ || slices_[k].present) {
    throw std::logic_error("SliceSmoother: slice index out of range or added twice");
  }
  Slice& s = slices_[k];
  s.present = true;
  s.z = z_um;
  s.lateral = buffer(values.size());
  blur_line_pass(kernel_x_, values.data(), s.lateral.data(), width_, height_, true);
  blur_line_pass(kernel_y_, s.lateral.data(), values.data(), width_, height_, false);
  s.lateral.swap(values);
  recycle(values);

  // Slices whose window this one may complete: k itself, and on each side
  // those j for which every slice between j and k lies within reach of j
  // (windows are contiguous, so k is then inside j's window or just beyond it).
  std::vector<int> finished;
  auto try_finish = [&](int j) {
    if (slices_[j].finished) return;
    if (const auto w = window(j)) {
      finish(j, *w);
      finished.push_back(j);
    }
  };
  try_finish(k);
  for (int dir : {-1, 1}) {
    const int near = k + dir;
    for (int j = near; j >= 0 && j < depth_ && slices_[j].present; j += dir) {
      if (j != near && std::abs(slices_[j].z - slices_[near].z) > reach_z_) break;
      try_finish(j);
    }
  }
  std::sort(finished.begin(), finished.end());
  for (int j : finished) {
    if (const auto w = window(j)) {
      for (int i = (*w)[0]; i <= (*w)[1]; ++i) drop_unneeded(i);
    }
  }
  return finished;
}

std::vector<float> SliceSmoother::take(int k) {
  Slice& s = slices_[k];
  if (!s.finished || s.taken) throw std::logic_error("SliceSmoother: slice not ready or taken");
  s.taken = true;
  return std::move(s.done);
}

std::size_t SliceSmoother::slices_held() const {
  std::size_t n = 0;
  for (const Slice& s : slices_) n += !s.lateral.empty();
  return n;
}

}  // namespace pinhole::processing::filters
