// The blurred indicator must equal the convolution of the object with the PSF.
// Reference: brute-force numerical convolution - for each lateral PSF offset the
// object's chord along z is exact, and its axial Gaussian integral is an erf; the
// lateral offsets are integrated on a fine grid.

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "pinhole/sim/ellipsoid_blur.hpp"
#include "pinhole/sim/quadrature.hpp"

namespace pinhole::sim {
namespace {

double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Brute-force convolution of the ellipsoid's indicator with the Gaussian PSF at p.
// The chord along z is exact (erf); the lateral integral runs over the ellipsoid's
// silhouette with sine substitutions that remove the square-root edges, so
// Gauss-Legendre converges fast (accuracy ~1e-7).
double brute_force(const Vec3& c, const Mat3& rotation, const Vec3& axes, const PsfSigmas& psf,
                   const Vec3& p) {
  const Mat3 m = rotation * diagonal({1 / (axes[0] * axes[0]), 1 / (axes[1] * axes[1]),
                                      1 / (axes[2] * axes[2])}) * transpose(rotation);
  // Silhouette {d : d^T P d <= m22} in (dx, dy).
  const double p00 = m[2][2] * m[0][0] - m[2][0] * m[2][0];
  const double p01 = m[2][2] * m[0][1] - m[2][0] * m[2][1];
  const double p11 = m[2][2] * m[1][1] - m[2][1] * m[2][1];
  const double det = p00 * p11 - p01 * p01;
  const double ux = std::sqrt(m[2][2] * p11 / det);
  const double sl = psf.lateral_um, reach = 7.0 * sl;
  const QuadratureRule rule = gauss_legendre(160);
  auto gauss = [&](double t) { return std::exp(-t * t / (2 * sl * sl)) / (std::sqrt(2 * M_PI) * sl); };
  // Integrates f over [lo, hi] (a sub-range of [mid - half, mid + half]) with t = mid + half sin(a).
  auto integrate = [&](double mid, double half, double lo, double hi, auto&& f) {
    if (!(lo < hi)) return 0.0;
    const double a0 = std::asin(std::clamp((lo - mid) / half, -1.0, 1.0));
    const double a1 = std::asin(std::clamp((hi - mid) / half, -1.0, 1.0));
    double sum = 0.0;
    for (std::size_t k = 0; k < rule.nodes.size(); ++k) {
      const double a = 0.5 * (a0 + a1) + 0.5 * (a1 - a0) * rule.nodes[k];
      sum += 0.5 * (a1 - a0) * rule.weights[k] * half * std::cos(a) * f(mid + half * std::sin(a));
    }
    return sum;
  };
  const double px = p[0] - c[0], py = p[1] - c[1];
  return integrate(0.0, ux, std::max(-ux, px - reach), std::min(ux, px + reach), [&](double dx) {
    const double disc_y = p01 * p01 * dx * dx - p11 * (p00 * dx * dx - m[2][2]);
    if (disc_y <= 0) return 0.0;
    const double mid = -p01 * dx / p11, half = std::sqrt(disc_y) / p11;
    const double inner = integrate(mid, half, std::max(mid - half, py - reach), std::min(mid + half, py + reach), [&](double dy) {
      const double a = m[2][2], b = 2 * (m[2][0] * dx + m[2][1] * dy),
                   cc = m[0][0] * dx * dx + 2 * m[0][1] * dx * dy + m[1][1] * dy * dy - 1;
      const double disc = std::max(0.0, b * b - 4 * a * cc);
      const double z1 = c[2] + (-b - std::sqrt(disc)) / (2 * a);
      const double z2 = c[2] + (-b + std::sqrt(disc)) / (2 * a);
      return gauss(dy - py) * (phi((z2 - p[2]) / psf.axial_um) - phi((z1 - p[2]) / psf.axial_um));
    });
    return gauss(dx - px) * inner;
  });
}

// Points across the surface along several directions, from 3 sigma inside to 3 outside.
void expect_matches_brute_force(const Vec3& c, const Mat3& rotation, const Vec3& axes,
                                const PsfSigmas& psf, double tolerance) {
  const BlurredEllipsoid blur(c, rotation, axes, psf);
  double worst = 0.0;
  for (const Vec3& d : {Vec3{1, 0, 0}, Vec3{0, 0, 1}, Vec3{0.6, 0, 0.8}, Vec3{0.48, 0.6, 0.64},
                        Vec3{0, 0.8, -0.6}}) {
    // Surface point along d: c + d / sqrt(d^T M d).
    const Mat3 m = rotation * diagonal({1 / (axes[0] * axes[0]), 1 / (axes[1] * axes[1]),
                                        1 / (axes[2] * axes[2])}) * transpose(rotation);
    const double scale = 1.0 / std::sqrt(dot(d, m * d));
    const Vec3 surface = c + scale * d;
    const double reach = std::sqrt(d[0] * d[0] * psf.lateral_um * psf.lateral_um +
                                   d[1] * d[1] * psf.lateral_um * psf.lateral_um +
                                   d[2] * d[2] * psf.axial_um * psf.axial_um);
    for (double k : {-3.0, -1.5, -0.5, 0.0, 0.5, 1.5, 3.0}) {
      const Vec3 p = surface + (k * reach) * d;
      const double expected = brute_force(c, rotation, axes, psf, p);
      const double got = blur.value(p);
      worst = std::max(worst, std::abs(got - expected));
      EXPECT_NEAR(got, expected, tolerance) << "direction " << d[0] << "," << d[1] << "," << d[2]
                                            << " offset " << k;
    }
  }
  ::testing::Test::RecordProperty("worst_abs_error", std::to_string(worst));
}

const PsfSigmas kPsf{0.18 / kFwhmPerSigma, 0.49 / kFwhmPerSigma};  // CMFDA, NA 1.4 oil

TEST(BlurredBall, MatchesIsotropicBruteForce) {
  const double sigma = 0.2;
  for (double r : {0.0, 1e-6, 0.5, 0.9, 1.0, 1.1, 1.6}) {
    // 1-D radial integral of the Gaussian shell at distance r: direct 3-D quadrature.
    const PsfSigmas iso{sigma, sigma};
    const double expected = brute_force({0, 0, 0}, identity(), {1, 1, 1}, iso, {r, 0, 0});
    EXPECT_NEAR(blurred_ball(r, 1.0, sigma), expected, 1e-6) << "r = " << r;
  }
}

TEST(BlurredEllipsoid, BeadUnderAnisotropicPsfMatchesBruteForce) {
  expect_matches_brute_force({49.8, 49.8, 9.2}, identity(), {7.5, 7.5, 7.5}, kPsf, 1e-4);
}

TEST(BlurredEllipsoid, CellSizedEllipsoidInSurfaceModeMatchesBruteForce) {
  // A chondrocyte-like ellipsoid: smooth enough for the surface model, whose unequal
  // principal curvatures (after the axial rescaling) exercise the anisotropy correction.
  const Mat3 r = rotation_from_degrees({15, 50, 30});
  EXPECT_FALSE(BlurredEllipsoid({0, 0, 0}, r, {6, 5, 4}, kPsf).uses_exact_integration());
  expect_matches_brute_force({0, 0, 0}, r, {6, 5, 4}, kPsf, 2e-4);
}

TEST(BlurredEllipsoid, SmallSphereMatchesBruteForce) {
  expect_matches_brute_force({1, 2, 3}, identity(), {1.0, 1.0, 1.0}, kPsf, 1e-4);
}

TEST(BlurredEllipsoid, RotatedEllipsoidMatchesBruteForce) {
  expect_matches_brute_force({0, 0, 0}, rotation_from_degrees({30, 40, 20}), {4.0, 2.5, 1.5}, kPsf,
                             1e-4);
}

TEST(BlurredEllipsoid, SubResolutionBeadUsesQuadratureAndIntegratesToItsVolume) {
  const double r = 0.02;
  const BlurredEllipsoid blur({0, 0, 0}, identity(), {r, r, r}, kPsf);
  EXPECT_TRUE(blur.uses_exact_integration());
  // Sum of the blurred indicator over a fine grid = the object's volume.
  // A smooth blob: the trapezoid sum at half a sigma is already spectrally accurate.
  const double h = 0.04, hz = 0.1;
  double sum = 0.0;
  for (double x = -0.6; x <= 0.6; x += h)
    for (double y = -0.6; y <= 0.6; y += h)
      for (double z = -1.5; z <= 1.5; z += hz) sum += blur.value({x, y, z});
  const double volume = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(sum * h * h * hz / volume, 1.0, 0.01);
  // And its peak is the point-source value V / ((2 pi)^1.5 sl^2 sa).
  const double peak = volume / (std::pow(2 * M_PI, 1.5) * kPsf.lateral_um * kPsf.lateral_um * kPsf.axial_um);
  EXPECT_NEAR(blur.value({0, 0, 0}) / peak, 1.0, 0.02);
}

TEST(BlurredEllipsoid, MidSizeObjectMatchesBruteForce) {
  expect_matches_brute_force({0, 0, 0}, rotation_from_degrees({10, 60, 0}), {0.3, 0.2, 0.15}, kPsf,
                             1e-4);
}

TEST(BlurredEllipsoid, HalfMaximumVolumeOfTheBeadIsWithinAFractionOfAPercent) {
  // Half-maximum surface of the blurred 15 µm bead, found column by column.
  const double r = 7.5;
  const BlurredEllipsoid blur({0, 0, 0}, identity(), {r, r, r}, kPsf);
  const double h = 0.05;
  double volume = 0.0;
  for (double x = 0.5 * h; x < r + 0.5; x += h) {
    for (double y = 0.5 * h; y < r + 0.5; y += h) {
      if (blur.value({x, y, 0}) < 0.5) continue;
      double lo = 0.0, hi = r + 1.0;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (blur.value({x, y, mid}) >= 0.5 ? lo : hi) = mid;
      }
      volume += 8.0 * lo * h * h;  // two halves in z, four quadrants
    }
  }
  const double truth = 4.0 / 3.0 * M_PI * r * r * r;
  // The half-max surface sits ~sigma^2 H inside (H the mean curvature): about -0.1 %.
  EXPECT_NEAR(volume / truth - 1.0, 0.0, 0.003);
  EXPECT_LT(volume, truth);
}

}  // namespace
}  // namespace pinhole::sim
