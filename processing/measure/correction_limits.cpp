#include "measure/correction_limits.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pinhole::processing::mc {

namespace {

// Median of the chi distribution with 3 degrees of freedom: a ball of this
// radius (in units of sigma) keeps half of a standard 3-D Gaussian.
constexpr double kChi3Median = 1.5381722;

}  // namespace

CorrectionLimits::CorrectionLimits(const std::array<double, 3>& variance) {
  const double widest = std::max({variance[0], variance[1], variance[2]});
  const double sigma = std::sqrt(std::max(widest, 0.0));
  reach_ = kChi3Median * sigma;
  least_thickness_ = 2 * sigma;
}

// Outside: Steiner's formula for the outer parallel body of a convex
// surface, V + A r + M r^2 + (4 pi / 3) r^3, M = integral of H dA bounded by
// Minkowski's inequality M <= A^2 / (3 V) (equality for a ball), and never
// beyond the surface's box widened by r on each side. Inside: the inner
// parallel body loses at most A r.
CorrectionLimits::Range CorrectionLimits::volume(const Surface& s) const {
  const double r = reach_;
  const double v = s.volume_um3, a = s.area_um2;
  const double m = a * a / (3 * v);
  const double steiner = v + a * r + m * r * r + 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double box = (s.extent_um[0] + 2 * r) * (s.extent_um[1] + 2 * r) * (s.extent_um[2] + 2 * r);
  return {std::max(0.0, v - a * r), std::min(steiner, box)};
}

// Outside: the outer parallel body's area, A + 2 M r + 4 pi r^2, and never
// beyond the widened box's (a convex body inside another has less area).
// Inside: at least a ball's area for the least volume allowed (the
// isoperimetric inequality).
CorrectionLimits::Range CorrectionLimits::area(const Surface& s) const {
  const double r = reach_;
  const double v = s.volume_um3, a = s.area_um2;
  const double m = a * a / (3 * v);
  const double steiner = a + 2 * m * r + 4 * std::numbers::pi * r * r;
  const std::array<double, 3> e{s.extent_um[0] + 2 * r, s.extent_um[1] + 2 * r,
                                s.extent_um[2] + 2 * r};
  const double box = 2 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0]);
  const double least_volume = volume(s).lo;
  return {std::cbrt(36 * std::numbers::pi * least_volume * least_volume), std::min(steiner, box)};
}

double CorrectionLimits::held_volume(double volume_um3, const Surface& body,
                                     double corrected_um3) const {
  if (below_resolution(body)) return volume_um3;
  const double sign = volume_um3 < 0 ? -1.0 : 1.0;
  const Range r = volume(body);
  return sign * std::clamp(sign * corrected_um3, r.lo, r.hi);
}

}  // namespace pinhole::processing::mc
