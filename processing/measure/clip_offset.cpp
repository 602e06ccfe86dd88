#include "measure/clip_offset.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "threshold/censored_step_fit.hpp"

namespace pinhole::processing::mc {

namespace {

constexpr int kTable = 65;          // w = 0 .. 1
constexpr int kQuadrature = 241;    // nodes over +-6 sigma_q
constexpr double kMeanW = 1.0 / 3;  // E[n_z^2] over the sphere

double cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

}  // namespace

ClipOffset::ClipOffset(const ClipProfile& p) : p_(p) {
  // The level: the steepest point of the mean normal's smoothed profile.
  const auto [vp, vq] = variances(kMeanW);
  const double reach = 4 * std::sqrt(vp + vq);
  constexpr int kScan = 801;
  const double h = 2 * reach / (kScan - 1);
  double best = -1, best_x = 0;
  for (int i = 1; i + 1 < kScan; ++i) {
    const double x = -reach + i * h;
    const double slope = (smoothed(x - h, vp, vq) - smoothed(x + h, vp, vq)) / (2 * h);
    if (slope > best) best = slope, best_x = x;
  }
  level_ = smoothed(best_x, vp, vq);
  slope_contrast_ = best * std::sqrt(2 * std::numbers::pi * (vp + vq));
  table_.resize(kTable);
  for (int i = 0; i < kTable; ++i)
    table_[std::size_t(i)] = crossing(level_, double(i) / (kTable - 1));
}

std::pair<double, double> ClipOffset::variances(double w) const {
  const double px = 0.5 * (p_.psf_variance[0] + p_.psf_variance[1]);
  const double qx = 0.5 * (p_.prefilter_variance[0] + p_.prefilter_variance[1]);
  return {px * (1 - w) + p_.psf_variance[2] * w, qx * (1 - w) + p_.prefilter_variance[2] * w};
}

double ClipOffset::smoothed(double x, double psf_variance, double prefilter_variance) const {
  const double sp = std::sqrt(psf_variance);
  auto raw = [&](double at) {
    const double mean = p_.background + p_.contrast * cdf(-at / sp);
    const double v =
        std::max(1e-6, p_.background_variance + p_.gain * std::max(0.0, mean - p_.background));
    return threshold::censored_mean(mean, v, p_.top);
  };
  if (!(prefilter_variance > 0)) return raw(x);
  const double sq = std::sqrt(prefilter_variance), h = 12 * sq / (kQuadrature - 1);
  double sum = 0, weights = 0;
  for (int i = 0; i < kQuadrature; ++i) {
    const double y = -6 * sq + i * h, w = std::exp(-0.5 * y * y / prefilter_variance);
    sum += w * raw(x - y);
    weights += w;
  }
  return sum / weights;
}

// s falls with x: bisection between +-8 of the whole sigma.
double ClipOffset::crossing(double level, double w) const {
  const auto [vp, vq] = variances(w);
  double lo = -8 * std::sqrt(vp + vq), hi = -lo;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (smoothed(mid, vp, vq) > level ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double ClipOffset::offset_um(double w) const {
  const double t = std::clamp(w, 0.0, 1.0) * (kTable - 1);
  const int i = std::min(int(t), kTable - 2);
  const double f = t - i;
  return table_[std::size_t(i)] * (1 - f) + table_[std::size_t(i) + 1] * f;
}

ClipOffset::Move ClipOffset::move(double area, double nn_z, double mean_curvature) const {
  Move m;
  if (!(area > 0)) return m;
  const double d = offset_um(nn_z / area);
  m.volume = -d * area + 0.5 * d * d * mean_curvature;
  m.area = -d * mean_curvature + d * d * mean_curvature * mean_curvature / (4 * area);
  m.blur_scale = 1 - 0.5 * d * mean_curvature / area;
  return m;
}

}  // namespace pinhole::processing::mc
