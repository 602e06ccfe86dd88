#include "filters/slice_smoother.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "filters/vector_clones.hpp"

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

float kernel_sum(const std::vector<float>& kernel, int lo, int hi) {
  const int r = int(kernel.size() / 2);
  float sum = 0;
  for (int j = lo; j <= hi; ++j) sum += kernel[j + r];
  return sum;
}

// The kernels are symmetric (kernel[r - j] == kernel[r + j]): where the
// whole kernel fits, an output is kernel[r] * s[i] plus, in increasing j,
// kernel[r + j] * (s[i - j] + s[i + j]), half the multiplications. The sums
// run kLanes pixels at a time, each lane its own pixel in that order, which
// the compiler vectorises with the lanes' sums in registers across the taps
// (not stored and reloaded once per tap); the pixels left over take the same
// steps one at a time, so every pixel gets the same bits.
constexpr int kLanes = 32;

// One row along x, renormalised at the ends so a flat row stays flat; the
// border weights are summed only where the kernel is cut.
PINHOLE_VECTOR_CLONES
void blur_row_x(const std::vector<float>& kernel, const float* __restrict s, float* __restrict d, int width) {
  const int r = int(kernel.size() / 2);
  const int first = std::min(r, width), last = std::max(first, width - r);  // full kernel
  const float* k = kernel.data() + r;
  const float full = kernel_sum(kernel, -r, r);
  int i = first;
  for (; i + kLanes <= last; i += kLanes) {
    float a[kLanes];
    for (int t = 0; t < kLanes; ++t) a[t] = k[0] * s[i + t];
    for (int j = 1; j <= r; ++j) {
      for (int t = 0; t < kLanes; ++t) a[t] += k[j] * (s[i + t - j] + s[i + t + j]);
    }
    for (int t = 0; t < kLanes; ++t) d[i + t] = a[t] / full;
  }
  for (; i < last; ++i) {
    float a = k[0] * s[i];
    for (int j = 1; j <= r; ++j) a += k[j] * (s[i - j] + s[i + j]);
    d[i] = a / full;
  }
  for (i = 0; i < width; ++i) {
    if (i == first) i = last;
    if (i >= width) break;
    const int lo = std::max(-r, -i), hi = std::min(r, width - 1 - i);
    float a = 0;
    for (int j = lo; j <= hi; ++j) a += k[j] * s[i + j];
    d[i] = a / kernel_sum(kernel, lo, hi);
  }
}

// d = k * s, d += k * (s + t), d += k * s, d /= w: blur_row_y's passes, each
// its own function so that the compiler knows the rows apart (restrict on
// parameters) and vectorises them without run-time overlap checks.
PINHOLE_VECTOR_CLONES
void row_scaled(float* __restrict d, const float* __restrict s, float k, int n) {
  for (int x = 0; x < n; ++x) d[x] = k * s[x];
}
PINHOLE_VECTOR_CLONES
void row_add_pair(float* __restrict d, const float* __restrict s, const float* __restrict t, float k, int n) {
  for (int x = 0; x < n; ++x) d[x] += k * (s[x] + t[x]);
}
PINHOLE_VECTOR_CLONES
void row_add(float* __restrict d, const float* __restrict s, float k, int n) {
  for (int x = 0; x < n; ++x) d[x] += k * s[x];
}
PINHOLE_VECTOR_CLONES
void row_divide(float* __restrict d, float w, int n) {
  for (int x = 0; x < n; ++x) d[x] /= w;
}

// Output row d along y from the rows at offsets lo..hi (rows[j - lo]), the
// same way; cut at the slice's top and bottom, each row in increasing offset.
// Summed in d itself (in L1), one row or pair of rows at a time.
void blur_row_y(const std::vector<float>& kernel, int lo, int hi, const float* const* rows, float* d, int width) {
  const int r = int(kernel.size() / 2);
  const float* k = kernel.data() + r;
  const float* const* at = rows - lo;  // at[j]: the row at offset j
  if (lo == -r && hi == r) {
    row_scaled(d, at[0], k[0], width);
    for (int j = 1; j <= r; ++j) row_add_pair(d, at[-j], at[j], k[j], width);
  } else {
    row_scaled(d, at[lo], k[lo], width);
    for (int j = lo + 1; j <= hi; ++j) row_add(d, at[j], k[j], width);
  }
  row_divide(d, kernel_sum(kernel, lo, hi), width);
}

}  // namespace

// The lateral blur of one slice, in place: along x, then along y. The
// x-blurred rows go through a ring of 2 r + 1 rows (r: the y kernel's
// radius), each computed just before the y pass first needs it, and row y of
// the slice is overwritten only after the ring has taken it: no second
// slice-sized buffer, and the rows are still in L1 when read again.
void SliceSmoother::blur_laterally(float* slice) {
  const int r = int(kernel_y_.size() / 2);
  const int ring_rows = 2 * r + 1;
  ring_.resize(std::size_t(ring_rows) * width_);
  auto ring_row = [&](int y) { return ring_.data() + std::size_t(y % ring_rows) * width_; };
  std::vector<const float*>& rows = ring_row_pointers_;
  rows.resize(std::size_t(ring_rows));
  int next = 0;  // the next row to blur along x into the ring
  for (int y = 0; y < height_; ++y) {
    for (; next <= std::min(height_ - 1, y + r); ++next) {
      blur_row_x(kernel_x_, slice + std::size_t(next) * width_, ring_row(next), width_);
    }
    const int lo = std::max(-r, -y), hi = std::min(r, height_ - 1 - y);
    for (int j = lo; j <= hi; ++j) rows[std::size_t(j - lo)] = ring_row(y + j);
    blur_row_y(kernel_y_, lo, hi, rows.data(), slice + std::size_t(y) * width_, width_);
  }
}

namespace {

// dst = w * src and dst += w * src, for each sample type the window may hold.
PINHOLE_VECTOR_CLONES
void store_scaled(float* __restrict dst, const std::uint8_t* __restrict src, float w, std::size_t n) {
  for (std::size_t p = 0; p < n; ++p) dst[p] = w * float(src[p]);
}
PINHOLE_VECTOR_CLONES
void add_scaled(float* __restrict dst, const std::uint8_t* __restrict src, float w, std::size_t n) {
  for (std::size_t p = 0; p < n; ++p) dst[p] += w * float(src[p]);
}
PINHOLE_VECTOR_CLONES
void store_scaled(float* __restrict dst, const std::uint16_t* __restrict src, float w, std::size_t n) {
  for (std::size_t p = 0; p < n; ++p) dst[p] = w * float(src[p]);
}
PINHOLE_VECTOR_CLONES
void add_scaled(float* __restrict dst, const std::uint16_t* __restrict src, float w, std::size_t n) {
  for (std::size_t p = 0; p < n; ++p) dst[p] += w * float(src[p]);
}
PINHOLE_VECTOR_CLONES
void store_scaled(float* __restrict dst, const float* __restrict src, float w, std::size_t n) {
  for (std::size_t p = 0; p < n; ++p) dst[p] = w * src[p];
}
PINHOLE_VECTOR_CLONES
void add_scaled(float* __restrict dst, const float* __restrict src, float w, std::size_t n) {
  for (std::size_t p = 0; p < n; ++p) dst[p] += w * src[p];
}
void scaled(const SliceInput& in, std::size_t begin, float* dst, float w, std::size_t n, bool first) {
  switch (in.type) {
    case SliceInput::Type::U8: {
      const auto* src = static_cast<const std::uint8_t*>(in.samples()) + begin;
      return first ? store_scaled(dst, src, w, n) : add_scaled(dst, src, w, n);
    }
    case SliceInput::Type::U16: {
      const auto* src = static_cast<const std::uint16_t*>(in.samples()) + begin;
      return first ? store_scaled(dst, src, w, n) : add_scaled(dst, src, w, n);
    }
    case SliceInput::Type::F32: {
      const auto* src = static_cast<const float*>(in.samples()) + begin;
      return first ? store_scaled(dst, src, w, n) : add_scaled(dst, src, w, n);
    }
  }
}

// dst = sum over j of weight[j] * src[j], per pixel in increasing j, the first
// term stored rather than added to 0 (the same bits: the samples are >= 0).
// Block by block, so that dst stays in the cache while every source streams
// past once, instead of dst going through the cache once per source. (Their
// replaced samples are added after the lateral pass: add_blurred_deltas().)
void weighted_sum(const std::vector<const SliceInput*>& src, const std::vector<float>& weight, float* dst,
                  std::size_t n) {
  constexpr std::size_t kBlock = 16384;  // 64 KB of dst
  for (std::size_t begin = 0; begin < n; begin += kBlock) {
    const std::size_t count = std::min(n - begin, kBlock);
    for (std::size_t j = 0; j < src.size(); ++j) scaled(*src[j], begin, dst + begin, weight[j], count, j == 0);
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

void SliceSmoother::finish(int k, const std::array<int, 2>& w, float* out) {
  Slice& s = slices_[k];
  const std::size_t n = std::size_t(width_) * height_;
  std::vector<double>& weight = z_weights_;
  std::vector<const SliceInput*>& sources = z_sources_;
  std::vector<float>& factors = z_factors_;
  weight.clear();
  sources.clear();
  factors.clear();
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
    sources.push_back(&slices_[j].input);
    factors.push_back(float(f));
  }
  weighted_sum(sources, factors, out, n);
  blur_laterally(out);
  s.variance_z = second - mean * mean;
  s.window_first = w[0];
  s.z_factors = factors;
  s.finished = true;
  // The inputs' replaced samples, as differences from the samples.
  window_deltas_.resize(sources.size());
  bool any = false;
  for (std::size_t j = 0; j < sources.size(); ++j) {
    Deltas& d = window_deltas_[j];
    d.clear();
    for (const auto& [at, value] : sources[j]->replaced) d.emplace_back(at, value - sources[j]->sample(at));
    any = any || !d.empty();
  }
  if (any) {
    add_blurred_deltas(k, [&](int j) { return &window_deltas_[std::size_t(j - w[0])]; }, out);
  }
}

std::vector<float> SliceSmoother::border_sums(const std::vector<float>& kernel, int n) {
  const int r = int(kernel.size() / 2);
  std::vector<float> sums(std::size_t(std::max(n, 0)));
  for (int i = 0; i < n; ++i) sums[std::size_t(i)] = kernel_sum(kernel, std::max(-r, -i), std::min(r, n - 1 - i));
  return sums;
}

void SliceSmoother::add_blurred_deltas(int k, const std::function<const Deltas*(int)>& deltas, float* out) {
  const Slice& s = slices_[k];
  if (!s.finished) throw std::logic_error("SliceSmoother: deltas added before the slice was taken");
  // Their weighted sum per pixel: in increasing input, then merged by pixel
  // in that order (a stable sort keeps it).
  std::vector<std::pair<std::uint32_t, float>>& sum = delta_sum_;
  sum.clear();
  for (std::size_t j = 0; j < s.z_factors.size(); ++j) {
    const Deltas* d = deltas(s.window_first + int(j));
    if (!d) continue;
    for (const auto& [at, delta] : *d) sum.emplace_back(at, s.z_factors[j] * delta);
  }
  if (sum.empty()) return;
  std::stable_sort(sum.begin(), sum.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t kept = 0;
  for (std::size_t i = 0; i < sum.size(); ++i) {
    if (kept > 0 && sum[kept - 1].first == sum[i].first) {
      sum[kept - 1].second += sum[i].second;
    } else {
      sum[kept++] = sum[i];
    }
  }
  sum.resize(kept);
  if (sum_x_.empty()) {
    sum_x_ = border_sums(kernel_x_, width_);
    sum_y_ = border_sums(kernel_y_, height_);
  }
  const int rx = int(kernel_x_.size() / 2), ry = int(kernel_y_.size() / 2);
  for (const auto& [at, value] : sum) {
    const int x0 = int(at % std::uint32_t(width_)), y0 = int(at / std::uint32_t(width_));
    for (int y = std::max(0, y0 - ry); y <= std::min(height_ - 1, y0 + ry); ++y) {
      const float wy = kernel_y_[std::size_t(y0 - y + ry)] / sum_y_[std::size_t(y)];
      float* row = out + std::size_t(y) * std::size_t(width_);
      for (int x = std::max(0, x0 - rx); x <= std::min(width_ - 1, x0 + rx); ++x) {
        row[x] += value * wy * (kernel_x_[std::size_t(x0 - x + rx)] / sum_x_[std::size_t(x)]);
      }
    }
  }
}

void SliceSmoother::rows_with_deltas(int k, const std::function<const Deltas*(int)>& deltas,
                                     std::vector<std::uint8_t>& rows) const {
  const Slice& s = slices_[k];
  if (!s.finished) throw std::logic_error("SliceSmoother: deltas asked for before the slice was taken");
  rows.assign(std::size_t(height_), 0);
  const int ry = int(kernel_y_.size() / 2);
  for (std::size_t j = 0; j < s.z_factors.size(); ++j) {
    const Deltas* d = deltas(s.window_first + int(j));
    if (!d) continue;
    for (const auto& delta : *d) {
      const int y0 = int(delta.first / std::uint32_t(width_));
      for (int y = std::max(0, y0 - ry); y <= std::min(height_ - 1, y0 + ry); ++y) rows[std::size_t(y)] = 1;
    }
  }
}

void SliceSmoother::release_unneeded(int i) {
  Slice& s = slices_[i];
  if (!s.input.held()) return;
  const auto w = window(i);
  if (!w) return;
  for (int k = (*w)[0]; k <= (*w)[1]; ++k) {
    if (!slices_[k].finished) return;
  }
  s.input.release();
  released(i);
}

std::vector<int> SliceSmoother::add(int k, double z_um, SliceInput input) {
  if (k < 0 || k >= depth_ || slices_[k].present) {
    throw std::logic_error("SliceSmoother: slice index out of range or added twice");
  }
  Slice& s = slices_[k];
  s.present = true;
  s.z = z_um;
  s.input = std::move(input);

  // Slices whose window this one may complete: k itself, and on each side
  // those j for which every slice between j and k lies within reach of j
  // (windows are contiguous, so k is then inside j's window or just beyond it).
  std::vector<int> ready;
  auto try_ready = [&](int j) {
    if (slices_[j].ready) return;
    if (window(j)) {
      slices_[j].ready = true;
      ready.push_back(j);
    }
  };
  try_ready(k);
  for (int dir : {-1, 1}) {
    const int near = k + dir;
    for (int j = near; j >= 0 && j < depth_ && slices_[j].present; j += dir) {
      if (j != near && std::abs(slices_[j].z - slices_[near].z) > reach_z_) break;
      try_ready(j);
    }
  }
  std::sort(ready.begin(), ready.end());
  return ready;
}

// Both passes run here, not in add(): a push that completes several windows
// at once (the stack's last slice completes the last reach's worth) holds
// one finished slice at a time if the caller takes them one at a time.
std::vector<float> SliceSmoother::take(int k) {
  Slice& s = slices_[k];
  if (!s.ready || s.finished) throw std::logic_error("SliceSmoother: slice not ready or taken");
  const std::array<int, 2> w = *window(k);
  std::vector<float> out = buffer(std::size_t(width_) * height_);
  finish(k, w, out.data());
  for (int i = w[0]; i <= w[1]; ++i) release_unneeded(i);
  return out;
}

double SliceSmoother::variance_z_um2(int k) const {
  if (!slices_[k].finished) throw std::logic_error("SliceSmoother: z variance asked before the slice was taken");
  return slices_[k].variance_z;
}

std::size_t SliceSmoother::slices_held() const {
  std::size_t n = 0;
  for (const Slice& s : slices_) n += s.input.held();
  return n;
}

}  // namespace pinhole::processing::filters
