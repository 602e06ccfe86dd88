#include "psf/smoothed_stack.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pinhole::processing::psf {

namespace {

constexpr double kReach = 4.0;  // the kernel's truncation, in sigma

void refuse(const std::string& what) {
  throw std::invalid_argument("PSF estimate: " + what);
}

// Weights exp(-u^2 / (2 sigma^2)) for |u| <= 4 sigma at integer offsets of a
// grid of spacing h, offset -r .. r.
std::vector<double> lateral_weights(double sigma_um, double h_um) {
  const int r = int(std::floor(kReach * sigma_um / h_um + 1e-9));
  std::vector<double> w(std::size_t(2 * r + 1));
  for (int i = -r; i <= r; ++i) {
    const double u = i * h_um / sigma_um;
    w[std::size_t(i + r)] = std::exp(-0.5 * u * u);
  }
  return w;
}

// The indices [lo, hi] of the positions within 4 sigma of p.
std::pair<int, int> lateral_range(double p, double sigma, double h, int n) {
  const int lo = std::max(0, int(std::ceil((p - kReach * sigma) / h - 1e-9)));
  const int hi = std::min(n - 1, int(std::floor((p + kReach * sigma) / h + 1e-9)));
  return {lo, hi};
}

std::pair<int, int> z_range(const std::vector<double>& z, double p, double sigma) {
  const auto lo = std::lower_bound(z.begin(), z.end(), p - kReach * sigma);
  const auto hi = std::upper_bound(z.begin(), z.end(), p + kReach * sigma);
  return {int(lo - z.begin()), int(hi - z.begin()) - 1};
}

// w, dw/dp, d2w/dp2 at the samples [lo, hi] of one axis for a point p.
struct AxisWeights {
  std::vector<double> w0, w1, w2;
  double d0 = 0, d1 = 0, d2 = 0;  // their sums
};

AxisWeights axis_weights(double p, double sigma, int lo, int hi, const RawStack& raw, int axis) {
  AxisWeights a;
  const double s2 = sigma * sigma;
  for (int i = lo; i <= hi; ++i) {
    const double u = p - raw.position(axis, i);
    const double w = std::exp(-0.5 * u * u / s2);
    const double w1 = -u / s2 * w;
    const double w2 = (u * u / (s2 * s2) - 1 / s2) * w;
    a.w0.push_back(w);
    a.w1.push_back(w1);
    a.w2.push_back(w2);
    a.d0 += w;
    a.d1 += w1;
    a.d2 += w2;
  }
  return a;
}

}  // namespace

RawStack::RawStack(const Grid& grid, std::span<const SliceView> slices,
                   std::span<const double> z_um)
    : width_(grid.width),
      height_(grid.height),
      depth_(grid.depth),
      bits_(8),
      px_(grid.pixel_x_um),
      py_(grid.pixel_y_um),
      z_(z_um.begin(), z_um.end()) {
  if (width_ < 1 || height_ < 1 || depth_ < 1) refuse("the grid is empty");
  if (!(px_ > 0) || !(py_ > 0) || !std::isfinite(px_) || !std::isfinite(py_)) {
    refuse("pixel sizes must be positive (got " + std::to_string(px_) + " x " +
           std::to_string(py_) + " um)");
  }
  if (slices.size() != std::size_t(depth_)) {
    refuse(std::to_string(slices.size()) + " slices for a grid of depth " + std::to_string(depth_));
  }
  if (z_.size() != std::size_t(depth_)) {
    refuse(std::to_string(z_.size()) + " z positions for " + std::to_string(depth_) + " slices");
  }
  for (int k = 0; k < depth_; ++k) {
    const SliceView& v = slices[std::size_t(k)];
    const std::string where = "slice " + std::to_string(k) + ": ";
    if (v.width != width_ || v.height != height_) {
      refuse(where + std::to_string(v.width) + " x " + std::to_string(v.height) +
             " pixels, the grid has " + std::to_string(width_) + " x " + std::to_string(height_));
    }
    if (v.bits != 8 && v.bits != 16)
      refuse(where + std::to_string(v.bits) + " bits (8 or 16 only)");
    if (k == 0) bits_ = v.bits;
    if (v.bits != bits_)
      refuse(where + std::to_string(v.bits) + " bits after " + std::to_string(bits_) +
             "-bit slices");
    if (!v.data) refuse(where + "no pixels");
    const std::size_t row = std::size_t(width_) * (bits_ / 8);
    if (v.row_stride_bytes != 0 && v.row_stride_bytes < row)
      refuse(where + "row stride shorter than a row");
    if (!std::isfinite(z_[std::size_t(k)])) refuse(where + "z is not finite");
    if (k > 0 && !(z_[std::size_t(k)] > z_[std::size_t(k - 1)])) {
      refuse(where + "z " + std::to_string(z_[std::size_t(k)]) + " um does not increase (slice " +
             std::to_string(k - 1) + " is at " + std::to_string(z_[std::size_t(k - 1)]) + " um)");
    }
    base_.push_back(static_cast<const unsigned char*>(v.data));
    stride_.push_back(v.row_stride_bytes ? v.row_stride_bytes : row);
  }
}

SmoothedStack::SmoothedStack(const RawStack& raw, const Vec3& sigma_um)
    : raw_(raw), sigma_(sigma_um) {
  const int w = raw.width(), h = raw.height(), d = raw.depth();
  const std::size_t plane = std::size_t(w) * h;
  values_.assign(plane * d, 0.0f);
  // z first, from the raw samples, weights from each slice's own z.
  std::vector<double> acc(plane);
  for (int k = 0; k < d; ++k) {
    const auto [lo, hi] = z_range(raw.z_um(), raw.z_um()[std::size_t(k)], sigma_[2]);
    std::fill(acc.begin(), acc.end(), 0.0);
    double sum = 0;
    for (int j = lo; j <= hi; ++j) {
      const double u = (raw.z_um()[std::size_t(j)] - raw.z_um()[std::size_t(k)]) / sigma_[2];
      const double wt = std::exp(-0.5 * u * u);
      sum += wt;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) acc[std::size_t(y) * w + x] += wt * raw.at(x, y, j);
    }
    float* out = &values_[plane * k];
    for (std::size_t p = 0; p < plane; ++p) out[p] = float(acc[p] / sum);
  }
  // Then x and y in place, slice by slice.
  for (int axis = 0; axis < 2; ++axis) {
    const std::vector<double> wt = lateral_weights(sigma_[std::size_t(axis)], raw.pixel(axis));
    const int r = int(wt.size() / 2);
    const int n = axis == 0 ? w : h, lines = axis == 0 ? h : w;
    const std::size_t step = axis == 0 ? 1 : std::size_t(w);
    std::vector<double> line(static_cast<std::size_t>(n));
    for (int k = 0; k < d; ++k) {
      for (int l = 0; l < lines; ++l) {
        float* first = &values_[plane * k + (axis == 0 ? std::size_t(l) * w : std::size_t(l))];
        for (int i = 0; i < n; ++i) line[std::size_t(i)] = first[i * step];
        for (int i = 0; i < n; ++i) {
          double a = 0, s = 0;
          for (int j = std::max(0, i - r); j <= std::min(n - 1, i + r); ++j) {
            a += wt[std::size_t(j - i + r)] * line[std::size_t(j)];
            s += wt[std::size_t(j - i + r)];
          }
          first[i * step] = float(a / s);
        }
      }
    }
  }
  // The kernels' own variance and white-noise gain, away from the borders.
  const double mean_dz = d > 1 ? (raw.z_um().back() - raw.z_um().front()) / (d - 1) : 1.0;
  noise_gain_ = 1;
  for (int axis = 0; axis < 3; ++axis) {
    const double hh = axis == 2 ? mean_dz : raw.pixel(axis);
    const std::vector<double> wt = lateral_weights(sigma_[std::size_t(axis)], hh);
    const int r = int(wt.size() / 2);
    double s = 0, s2 = 0, m2 = 0;
    for (int i = -r; i <= r; ++i) {
      const double x = wt[std::size_t(i + r)];
      s += x;
      s2 += x * x;
      m2 += x * (i * hh) * (i * hh);
    }
    kernel_variance_[std::size_t(axis)] = m2 / s;
    noise_gain_ *= s2 / (s * s);
  }
}

namespace {

// The samples along `axis` within the kernel of node i, and their weights.
void node_weights(const RawStack& raw, const Vec3& sigma, int axis, int i, int& lo, int& hi,
                  std::vector<double>& w) {
  const double p = raw.position(axis, i);
  const auto range =
      axis == 2 ? z_range(raw.z_um(), p, sigma[2])
                : lateral_range(p, sigma[std::size_t(axis)], raw.pixel(axis), raw.extent(axis));
  lo = range.first;
  hi = range.second;
  w.clear();
  for (int j = lo; j <= hi; ++j) {
    const double u = (raw.position(axis, j) - p) / sigma[std::size_t(axis)];
    w.push_back(std::exp(-0.5 * u * u));
  }
}

}  // namespace

double SmoothedStack::self_weight(int axis, int i) const {
  int lo = 0, hi = 0;
  std::vector<double> w;
  node_weights(raw_, sigma_, axis, i, lo, hi, w);
  double s = 0;
  for (double x : w) s += x;
  return w[std::size_t(i - lo)] / s;
}

double SmoothedStack::weight_gain(int axis, int i) const {
  int lo = 0, hi = 0;
  std::vector<double> w;
  node_weights(raw_, sigma_, axis, i, lo, hi, w);
  double s = 0, s2 = 0;
  for (double x : w) s += x, s2 += x * x;
  return s2 / (s * s);
}

double SmoothedStack::line_smoothed(int axis, const std::array<int, 3>& v) const {
  int lo = 0, hi = 0;
  std::vector<double> w;
  node_weights(raw_, sigma_, axis, v[std::size_t(axis)], lo, hi, w);
  double s = 0, a = 0;
  std::array<int, 3> at = v;
  for (int j = lo; j <= hi; ++j) {
    at[std::size_t(axis)] = j;
    const double x = w[std::size_t(j - lo)];
    s += x;
    a += x * raw_.at(at[0], at[1], at[2]);
  }
  return a / s;
}

bool SmoothedStack::reaches(const Vec3& p) const {
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = raw_.position(axis, 0), hi = raw_.position(axis, raw_.extent(axis) - 1);
    const double reach = kReach * sigma_[std::size_t(axis)];
    if (p[std::size_t(axis)] - reach < lo || p[std::size_t(axis)] + reach > hi) return false;
  }
  return true;
}

SmoothedStack::Local SmoothedStack::local(const Vec3& p) const {
  return evaluate(p, -1, {});
}

SmoothedStack::Local SmoothedStack::local_without_line(const Vec3& p, int axis,
                                                       const std::array<int, 3>& v) const {
  return evaluate(p, axis, v);
}

SmoothedStack::Local SmoothedStack::evaluate(const Vec3& p, int line_axis,
                                             const std::array<int, 3>& line) const {
  const auto [x0, x1] = lateral_range(p[0], sigma_[0], raw_.pixel(0), raw_.width());
  const auto [y0, y1] = lateral_range(p[1], sigma_[1], raw_.pixel(1), raw_.height());
  const auto [z0, z1] = z_range(raw_.z_um(), p[2], sigma_[2]);
  Local out;
  if (x1 < x0 || y1 < y0 || z1 < z0) return out;
  const AxisWeights w[3] = {axis_weights(p[0], sigma_[0], x0, x1, raw_, 0),
                            axis_weights(p[1], sigma_[1], y0, y1, raw_, 1),
                            axis_weights(p[2], sigma_[2], z0, z1, raw_, 2)};
  const AxisWeights &wx = w[0], &wy = w[1], &wz = w[2];
  // N[a][b][c] = sum d^a/dx^a d^b/dy^b d^c/dz^c w * v, a + b + c <= 2; D the same of w alone.
  double n[3][3][3] = {}, d[3][3][3] = {};
  for (int k = z0; k <= z1; ++k) {
    double t[3][3] = {};
    for (int j = y0; j <= y1; ++j) {
      double r[3] = {};
      for (int i = x0; i <= x1; ++i) {
        const double v = raw_.at(i, j, k);
        const std::size_t ii = std::size_t(i - x0);
        r[0] += wx.w0[ii] * v;
        r[1] += wx.w1[ii] * v;
        r[2] += wx.w2[ii] * v;
      }
      const std::size_t jj = std::size_t(j - y0);
      const double wyj[3] = {wy.w0[jj], wy.w1[jj], wy.w2[jj]};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; a + b < 3; ++b) t[a][b] += wyj[b] * r[a];
    }
    const std::size_t kk = std::size_t(k - z0);
    const double wzk[3] = {wz.w0[kk], wz.w1[kk], wz.w2[kk]};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; a + b < 3; ++b)
        for (int c = 0; a + b + c < 3; ++c) n[a][b][c] += wzk[c] * t[a][b];
  }
  const double dsum[3][3] = {{wx.d0, wx.d1, wx.d2}, {wy.d0, wy.d1, wy.d2}, {wz.d0, wz.d1, wz.d2}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; a + b < 3; ++b)
      for (int c = 0; a + b + c < 3; ++c) d[a][b][c] = dsum[0][a] * dsum[1][b] * dsum[2][c];
  if (line_axis >= 0) {
    // The line's own part: its samples along line_axis, the other two axes'
    // weights at the line's indices.
    const int lo[3] = {x0, y0, z0}, hi[3] = {x1, y1, z1};
    double own[3][3] = {};  // [axis][derivative]: the other axes' weight at the line
    bool inside = true;
    for (int ax = 0; ax < 3; ++ax) {
      if (ax == line_axis) continue;
      const int idx = line[std::size_t(ax)];
      if (idx < lo[ax] || idx > hi[ax]) inside = false;
      if (!inside) break;
      const std::size_t q = std::size_t(idx - lo[ax]);
      own[ax][0] = w[ax].w0[q];
      own[ax][1] = w[ax].w1[q];
      own[ax][2] = w[ax].w2[q];
    }
    if (inside) {
      double along[3] = {};
      std::array<int, 3> at = line;
      const AxisWeights& wa = w[line_axis];
      for (int i = lo[line_axis]; i <= hi[line_axis]; ++i) {
        at[std::size_t(line_axis)] = i;
        const double v = raw_.at(at[0], at[1], at[2]);
        const std::size_t q = std::size_t(i - lo[line_axis]);
        along[0] += wa.w0[q] * v;
        along[1] += wa.w1[q] * v;
        along[2] += wa.w2[q] * v;
      }
      const double along_d[3] = {wa.d0, wa.d1, wa.d2};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; a + b < 3; ++b)
          for (int c = 0; a + b + c < 3; ++c) {
            const int order[3] = {a, b, c};
            double fn = 1, fd = 1;
            for (int ax = 0; ax < 3; ++ax) {
              if (ax == line_axis) {
                fn *= along[order[ax]];
                fd *= along_d[order[ax]];
              } else {
                fn *= own[ax][order[ax]];
                fd *= own[ax][order[ax]];
              }
            }
            n[a][b][c] -= fn;
            d[a][b][c] -= fd;
          }
    }
  }
  // s = N / D: the quotient's derivatives.
  const double dd = d[0][0][0];
  const Vec3 d1{d[1][0][0], d[0][1][0], d[0][0][1]};
  const Mat3 d2{{{d[2][0][0], d[1][1][0], d[1][0][1]},
                 {d[1][1][0], d[0][2][0], d[0][1][1]},
                 {d[1][0][1], d[0][1][1], d[0][0][2]}}};
  const Vec3 n1{n[1][0][0], n[0][1][0], n[0][0][1]};
  const Mat3 n2{{{n[2][0][0], n[1][1][0], n[1][0][1]},
                 {n[1][1][0], n[0][2][0], n[0][1][1]},
                 {n[1][0][1], n[0][1][1], n[0][0][2]}}};
  out.value = n[0][0][0] / dd;
  for (std::size_t i = 0; i < 3; ++i) out.gradient[i] = (n1[i] - out.value * d1[i]) / dd;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      out.hessian[i][j] =
          (n2[i][j] - out.gradient[i] * d1[j] - out.gradient[j] * d1[i] - out.value * d2[i][j]) /
          dd;
    }
  }
  return out;
}

}  // namespace pinhole::processing::psf
