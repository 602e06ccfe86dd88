// Where the iso-surface of a clipped, smoothed edge lies (clip_offset.hpp):
// the unclipped limit, a Monte-Carlo profile under shot noise, and the
// parallel-surface moves on a ball.

#include "measure/clip_offset.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace pinhole::processing::mc {
namespace {

double Phi(double z) {
  return 0.5 * std::erfc(-z / std::numbers::sqrt2);
}

ClipProfile confocal(double contrast, double top) {
  ClipProfile p;
  p.background = 10;
  p.contrast = contrast;
  p.top = top;
  p.gain = contrast / 30;  // 30 photons in the plateau
  p.background_variance = p.gain * p.background;
  p.psf_variance = {0.106 * 0.106, 0.106 * 0.106, 0.297 * 0.297};
  p.prefilter_variance = {0.0625, 0.0625, 0.0625};
  return p;
}

TEST(ClipOffset, UnclippedEdgeIsMeasuredAtItsHalfMaximum) {
  const ClipOffset c(confocal(240, 1e9));
  EXPECT_NEAR(c.level(), 10 + 120, 0.05);
  for (double w : {0.0, 0.4, 1.0}) EXPECT_NEAR(c.offset_um(w), 0.0, 2e-4) << w;
  EXPECT_NEAR(c.slope_contrast(), 240, 0.5);
}

// The smoothed profile by sampling: shot noise, clipped, then the
// prefilter's Gaussian on a fine grid along the normal.
double sampled_crossing(const ClipProfile& p, double w, double level) {
  const double vp = p.psf_variance[0] * (1 - w) + p.psf_variance[2] * w;
  const double vq = p.prefilter_variance[0] * (1 - w) + p.prefilter_variance[2] * w;
  const double h = 0.002;
  const int n = 1001;  // +-1 um
  std::vector<double> raw(n);
  std::mt19937_64 rng(11);
  for (int i = 0; i < n; ++i) {
    const double x = -1 + i * h, mean = p.background + p.contrast * Phi(-x / std::sqrt(vp));
    std::normal_distribution<double> noise(
        mean, std::sqrt(p.background_variance + p.gain * (mean - p.background)));
    double sum = 0;
    for (int k = 0; k < 4000; ++k) sum += std::min(p.top, noise(rng));
    raw[std::size_t(i)] = sum / 4000;
  }
  double prev = 0;
  for (int i = 0; i < n; ++i) {
    const double x = -1 + i * h;
    double s = 0, ws = 0;
    for (int j = 0; j < n; ++j) {
      const double y = x - (-1 + j * h), wt = std::exp(-0.5 * y * y / vq);
      s += wt * raw[std::size_t(j)];
      ws += wt;
    }
    s /= ws;
    if (i > 0 && s <= level && prev > level) return x - h * (level - s) / (prev - s);
    prev = s;
  }
  return NAN;
}

TEST(ClipOffset, ClippedEdgeCrossingMatchesSampledProfile) {
  for (double contrast : {300.0, 521.0, 640.0}) {
    const ClipProfile p = confocal(contrast, 255);
    const ClipOffset c(p);
    EXPECT_GT(c.level(), p.background);
    EXPECT_LT(c.level(), p.top);
    for (double w : {0.0, 1.0}) {
      // Sampling noise of the reference: about 1 nm.
      EXPECT_NEAR(c.offset_um(w), sampled_crossing(p, w, c.level()), 0.003) << contrast << " " << w;
    }
    EXPECT_GT(c.offset_um(1), c.offset_um(0));  // the axial blur is wider
  }
}

TEST(ClipOffset, MovesAreThoseOfTheParallelSurfaceOnABall) {
  const ClipOffset c(confocal(521, 255));
  const double r = 4, d = c.offset_um(1.0 / 3);
  const double area = 4 * std::numbers::pi * r * r, two_m = 8 * std::numbers::pi * r;
  // The tile's normal spread of a ball: A / 3 along z.
  const ClipOffset::Move m = c.move(area, area / 3, two_m);
  const double inner = r - d;
  EXPECT_NEAR(m.volume, 4.0 / 3 * std::numbers::pi * (std::pow(inner, 3) - std::pow(r, 3)),
              4.0 / 3 * std::numbers::pi * std::abs(d * d * d) + 1e-9);
  EXPECT_NEAR(m.area, 4 * std::numbers::pi * (inner * inner - r * r), 1e-9);
  EXPECT_NEAR(m.blur_scale, inner / r, 1e-12);
}

}  // namespace
}  // namespace pinhole::processing::mc
