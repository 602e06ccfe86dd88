// The PSF estimate (processing/psf/): against phantoms of known blur, the
// curvature model against a numerically blurred ball, and the refusals. The
// accuracy sweep is psf_estimate_sweep_test.cpp.
#include "pinhole/processing/psf_estimate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "psf/curved_edge.hpp"
#include "support/measure_phantom.hpp"
#include "support/phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::PhantomSpec;

PsfEstimate estimate(const testing::Phantom& ph) {
  std::vector<SliceView> views;
  for (int k = 0; k < ph.grid.depth; ++k) views.push_back(testing::view_of(ph, k));
  return estimate_psf(ph.grid, views, ph.z_um);
}

std::string text(const PsfEstimate& e) {
  return (std::ostringstream() << e).str();
}

// A ball of radius r um with a margin of 1.5 um plus the axial blur's reach.
testing::Phantom ball(double r, double sxy, double sz, PhantomSpec spec = {}) {
  spec.psf_sigma_xy_um = sxy;
  spec.psf_sigma_z_um = sz;
  const double margin = 1.5 + 4 * sz;
  spec.width = spec.height = int(std::ceil(2 * (r + margin) / spec.pixel_x_um));
  spec.depth = int(std::ceil(2 * (r + margin) / spec.step_z_um));
  Ellipsoid e;
  e.center_um = {r + margin + 0.037, r + margin - 0.061, r + margin + 0.023};
  e.semi_axes_um = {r, r, r};
  return testing::render(spec, {e});
}

void expect_within(const PsfEstimate& e, const testing::Phantom& ph, double tolerance) {
  ASSERT_TRUE(e.estimable) << e.reason;
  EXPECT_NEAR(e.sigma_xy_um / ph.blur_sigma_um[0], 1, tolerance) << text(e);
  EXPECT_NEAR(e.sigma_z_um / ph.blur_sigma_um[2], 1, tolerance) << text(e);
}

TEST(PsfEstimate, NoiseFreeBallAtTheReportsVoxel) {
  const auto ph = ball(3.0, 0.106, 0.297);
  const PsfEstimate e = estimate(ph);
  expect_within(e, ph, 0.03);
  EXPECT_GT(e.lateral_profiles, 200);
  EXPECT_GT(e.axial_profiles, 100);
  EXPECT_NEAR(e.contrast, 240, 2.5);
  EXPECT_NEAR(e.background, 10, 1.0);
  // The standard errors are small but not zero.
  EXPECT_GT(e.sigma_xy_se_um, 0);
  EXPECT_LT(e.sigma_xy_se_um, 0.02 * e.sigma_xy_um);
  EXPECT_LT(e.sigma_z_se_um, 0.02 * e.sigma_z_um);
}

TEST(PsfEstimate, SixteenBitReadsAsEightBit) {
  PhantomSpec spec;
  spec.bits = 16;
  spec.background = 400;
  spec.plateau = 30000;
  const auto ph16 = ball(3.0, 0.106, 0.297, spec);
  const auto ph8 = ball(3.0, 0.106, 0.297);
  const PsfEstimate e16 = estimate(ph16), e8 = estimate(ph8);
  expect_within(e16, ph16, 0.03);
  EXPECT_NEAR(e16.sigma_xy_um / e8.sigma_xy_um, 1, 0.01);
  EXPECT_NEAR(e16.sigma_z_um / e8.sigma_z_um, 1, 0.01);
  EXPECT_NEAR(e16.contrast, 29600, 300);
}

// The axial blur a little over a slice, on a small ball: the sweep's worst
// corner for sigma_z (it reads 4 % wide).
TEST(PsfEstimate, FinerPixelsAndCoarserSlices) {
  PhantomSpec spec;
  spec.pixel_x_um = spec.pixel_y_um = 0.1;
  spec.step_z_um = 0.3;
  const auto ph = ball(2.5, 0.127, 0.34, spec);
  expect_within(estimate(ph), ph, 0.05);
}

// A lateral FWHM of 0.20 um on 0.1946 um pixels: the phantom's sampled
// kernel there (0.44 pixel) is a staircase, which the sweep reads 6.5 %
// narrow. Blurred as a continuous Gaussian instead (rendered at a quarter
// pixel, averaged over 4 x 4: a detector integrating over its pixel), it reads
// within 2 %.
TEST(PsfEstimate, ContinuousBlurAtTheSamplingLimit) {
  const int fine = 4;
  const double h = 0.1946;
  PhantomSpec spec;
  spec.pixel_x_um = spec.pixel_y_um = h / fine;
  spec.psf_sigma_xy_um = 0.20 / 2.3548200450309493;
  spec.psf_sigma_z_um = 0.297;
  spec.supersampling = 2;
  const int w = 60;
  spec.width = spec.height = w * fine;
  spec.depth = 44;
  Ellipsoid e;
  e.center_um = {5.87, 5.81, 5.73};
  e.semi_axes_um = {3.2, 2.9, 3.0};
  const auto ph = testing::render(spec, {e});
  std::vector<std::vector<std::uint8_t>> planes(std::size_t(spec.depth),
                                                std::vector<std::uint8_t>(std::size_t(w) * w));
  for (int k = 0; k < spec.depth; ++k)
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        double sum = 0;
        for (int j = 0; j < fine; ++j)
          for (int i = 0; i < fine; ++i)
            sum += ph.coverage[std::size_t(x * fine + i) + std::size_t(y * fine + j) * spec.width +
                               std::size_t(k) * spec.width * spec.height];
        planes[std::size_t(k)][std::size_t(y) * w + x] =
            std::uint8_t(std::lround(10 + 240 * sum / (fine * fine)));
      }
  std::vector<SliceView> views;
  for (const auto& p : planes) views.push_back(SliceView{w, w, 8, p.data(), 0});
  const PsfEstimate est = estimate_psf(Grid{w, w, spec.depth, h, h}, views, ph.z_um);
  ASSERT_TRUE(est.estimable) << est.reason;
  // The fine rendering's blur plus the 4-sample average's ((h/4)^2 (16 - 1) / 12).
  const double truth = std::sqrt(ph.blur_sigma_um[0] * ph.blur_sigma_um[0] + 15 * h * h / 192);
  EXPECT_NEAR(est.sigma_xy_um / truth, 1, 0.02) << text(est) << ", truth " << truth;
  EXPECT_NEAR(est.sigma_z_um / ph.blur_sigma_um[2], 1, 0.03) << text(est);
}

TEST(PsfEstimate, NonUniformSlices) {
  PhantomSpec spec;
  spec.psf_sigma_xy_um = 0.106;
  spec.psf_sigma_z_um = 0.297;
  spec.width = spec.height = 60;
  spec.depth = 44;
  for (int k = 0; k < spec.depth; ++k) spec.z_um.push_back(k * 0.2622 + 0.05 * std::sin(1.7 * k));
  Ellipsoid e;
  e.center_um = {5.83, 5.79, 5.71};
  e.semi_axes_um = {3, 3, 3};
  const auto ph = testing::render(spec, {e});
  expect_within(estimate(ph), ph, 0.03);
}

// Several objects of different sizes and shapes in one stack, at a few tens
// of photons: within the standard error's reach of the truth.
TEST(PsfEstimate, PhotonLimitedField) {
  PhantomSpec spec;
  spec.width = 150;
  spec.height = 80;
  spec.depth = 46;
  spec.psf_sigma_xy_um = 0.106;
  spec.psf_sigma_z_um = 0.297;
  spec.background = 4;
  spec.plateau = 100;
  spec.photons_at_plateau = 20;
  std::vector<Ellipsoid> objects(3);
  objects[0].center_um = {4.0, 4.0, 6.0};
  objects[0].semi_axes_um = {2.2, 2.2, 2.2};
  objects[1].center_um = {11.5, 7.8, 5.9};
  objects[1].semi_axes_um = {3.6, 2.9, 3.1};
  std::mt19937_64 rng(5);
  objects[1].rotation = testing::random_rotation(rng);
  objects[2].center_um = {23.0, 7.6, 6.1};
  objects[2].semi_axes_um = {4.2, 4.2, 3.4};
  const auto ph = testing::render(spec, objects);
  const PsfEstimate e = estimate(ph);
  ASSERT_TRUE(e.estimable) << e.reason;
  EXPECT_NEAR(e.sigma_xy_um, ph.blur_sigma_um[0], 3 * e.sigma_xy_se_um + 0.01 * ph.blur_sigma_um[0])
      << text(e);
  EXPECT_NEAR(e.sigma_z_um, ph.blur_sigma_um[2], 3 * e.sigma_z_se_um + 0.01 * ph.blur_sigma_um[2])
      << text(e);
  EXPECT_LT(e.sigma_xy_se_um, 0.06 * e.sigma_xy_um);
  EXPECT_LT(e.sigma_z_se_um, 0.06 * e.sigma_z_um);
}

TEST(PsfEstimate, ClippedPlateauIsModelledAndNoted) {
  PhantomSpec spec;
  spec.photons_at_plateau = 30;  // plateau 250 of 255: a third of it clips
  const auto ph = ball(3.5, 0.106, 0.297, spec);
  const PsfEstimate e = estimate(ph);
  ASSERT_TRUE(e.estimable) << e.reason;
  EXPECT_NE(e.note.find("clipped"), std::string::npos) << e.note;
  EXPECT_NEAR(e.contrast, 240, 10);
  EXPECT_NEAR(e.sigma_z_um, ph.blur_sigma_um[2], 3 * e.sigma_z_se_um + 0.01 * ph.blur_sigma_um[2])
      << text(e);
}

TEST(PsfEstimate, ConstantStackIsNotEstimable) {
  const int w = 20, h = 20, d = 10;
  const std::vector<std::uint8_t> plane(std::size_t(w) * h, 77);
  std::vector<SliceView> views(d, SliceView{w, h, 8, plane.data(), 0});
  std::vector<double> z;
  for (int k = 0; k < d; ++k) z.push_back(0.3 * k);
  const PsfEstimate e = estimate_psf(Grid{w, h, d, 0.2, 0.2}, views, z);
  EXPECT_FALSE(e.estimable);
  EXPECT_NE(e.reason.find("no boundaries"), std::string::npos) << e.reason;
  EXPECT_NE(text(e).find("not estimable"), std::string::npos);
}

TEST(PsfEstimate, TinyObjectHasTooFewProfiles) {
  const auto ph = ball(0.5, 0.106, 0.297);
  const PsfEstimate e = estimate(ph);
  EXPECT_FALSE(e.estimable);
  EXPECT_NE(e.reason.find("too few boundary profiles"), std::string::npos) << e.reason;
}

// A rod through the whole stack has no boundary facing z: sz cannot be read.
TEST(PsfEstimate, RodThroughTheStackHasNoAxialProfiles) {
  PhantomSpec spec;
  spec.width = spec.height = 48;
  spec.depth = 24;
  spec.psf_sigma_xy_um = 0.106;
  spec.psf_sigma_z_um = 0.297;
  Ellipsoid rod;
  rod.center_um = {4.7, 4.6, 3.0};
  rod.semi_axes_um = {2.5, 2.5, 100};
  const auto ph = testing::render(spec, {rod});
  const PsfEstimate e = estimate(ph);
  EXPECT_FALSE(e.estimable);
  EXPECT_NE(e.reason.find(" 0 near z"), std::string::npos) << e.reason;
}

TEST(PsfEstimate, RefusesWhatIsNotAStack) {
  const std::vector<std::uint8_t> plane(100, 0);
  std::vector<SliceView> views(6, SliceView{10, 10, 8, plane.data(), 0});
  const std::vector<double> z{0, 0.3, 0.6, 0.9, 1.2, 1.5};
  EXPECT_THROW(estimate_psf(Grid{10, 10, 5, 0.2, 0.2}, views, z),
               std::invalid_argument);  // 6 slices, depth 5
  EXPECT_THROW(estimate_psf(Grid{10, 10, 6, 0.2, 0.2}, views, std::vector<double>{0, 0.3}),
               std::invalid_argument);
  const std::vector<double> back{0, 0.3, 0.6, 0.5, 1.2, 1.5};
  try {
    estimate_psf(Grid{10, 10, 6, 0.2, 0.2}, views, back);
    ADD_FAILURE() << "z going back was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("slice 3"), std::string::npos) << e.what();
  }
  views[2].bits = 12;
  EXPECT_THROW(estimate_psf(Grid{10, 10, 6, 0.2, 0.2}, views, z), std::invalid_argument);
  views[2].bits = 8;
  views[4].width = 9;
  EXPECT_THROW(estimate_psf(Grid{10, 10, 6, 0.2, 0.2}, views, z), std::invalid_argument);
  views[4].width = 10;
  EXPECT_THROW(estimate_psf(Grid{10, 10, 6, 0.0, 0.2}, views, z), std::invalid_argument);
}

// --- the curvature model (psf/curved_edge.hpp) against a blurred ball ---

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

// The blurred indicator of a ball of radius r at the origin, at q: P(|q + e|
// < r), e ~ N(0, diag(s2)): analytic along `along` (the axis nearest the
// normal, across which the indicator jumps), the other two by the trapezoid
// rule over +-6 sigma (exponentially convergent for a Gaussian weight and
// an integrand smooth across them).
double blurred_ball(const psf::Vec3& q, double r, const psf::Vec3& s2, int along) {
  const int n = 96;
  const int o1 = along == 0 ? 1 : 0, o2 = along == 2 ? 1 : 2;
  const double s1 = std::sqrt(s2[std::size_t(o1)]), s3 = std::sqrt(s2[std::size_t(o2)]);
  const double sa = std::sqrt(s2[std::size_t(along)]);
  double sum = 0, weights = 0;
  for (int i = 0; i <= n; ++i) {
    const double e1 = (-6 + 12.0 * i / n) * s1;
    const double w1 = std::exp(-0.5 * e1 * e1 / (s1 * s1));
    for (int j = 0; j <= n; ++j) {
      const double e2 = (-6 + 12.0 * j / n) * s3;
      const double w = w1 * std::exp(-0.5 * e2 * e2 / (s3 * s3));
      const double a = q[std::size_t(o1)] + e1, b = q[std::size_t(o2)] + e2;
      const double rho2 = r * r - a * a - b * b;
      double p = 0;
      if (rho2 > 0) {
        const double rho = std::sqrt(rho2), c = q[std::size_t(along)];
        p = normal_cdf((rho - c) / sa) - normal_cdf((-rho - c) / sa);
      }
      sum += w * p;
      weights += w;
    }
  }
  return sum / weights;
}

// Least-squares fit of Phi(-(d + shift) / sqrt(variance)) to the profile along
// the normal over +-4 planar widths, evenly spaced (as the estimate's
// profiles sample it at random offsets): returns {shift, variance}.
std::array<double, 2> fit_step(const std::vector<double>& d, const std::vector<double>& f,
                               double sn2) {
  double shift = 0, var = sn2;
  for (int it = 0; it < 50; ++it) {
    double a11 = 0, a12 = 0, a22 = 0, g1 = 0, g2 = 0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      const double s = std::sqrt(var), z = -(d[k] + shift) / s;
      const double phi = std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi);
      const double r = f[k] - normal_cdf(z);
      const double j1 = -phi / s, j2 = -phi * z / (2 * var);
      a11 += j1 * j1, a12 += j1 * j2, a22 += j2 * j2, g1 += j1 * r, g2 += j2 * r;
    }
    const double det = a11 * a22 - a12 * a12;
    shift += (a22 * g1 - a12 * g2) / det;
    var += (a11 * g2 - a12 * g1) / det;
  }
  return {shift, var};
}

TEST(PsfCurvedEdge, ProfileOfABlurredBall) {
  // The notes' confocal blur (sz / sx = 2.7) and the sweep's most elongated
  // (4.5), with what the model achieves on each: pointwise (share of the
  // contrast), the width a Gaussian-step fit reads (share of the planar
  // variance: the curvature adds up to 9 % and 30 %), the half-maximum
  // (share of sigma_n).
  struct Blur {
    psf::Vec3 s2;
    double pointwise, width, half;
  };
  for (const Blur& blur : {Blur{{0.12 * 0.12, 0.12 * 0.12, 0.32 * 0.32}, 0.007, 0.007, 0.01},
                           Blur{{0.085 * 0.085, 0.085 * 0.085, 0.38 * 0.38}, 0.015, 0.03, 0.03}})
    for (double r : {2.0, 3.0}) {
      const psf::Vec3& s2 = blur.s2;
      // Normals in the xz plane, within 25 degrees of x (lateral profiles) or of z (axial).
      for (double tilt_deg : {0.0, 12.0, 25.0, 65.0, 78.0, 90.0}) {
        const double a = tilt_deg * std::numbers::pi / 180;
        const psf::Vec3 n{std::cos(a), 0, std::sin(a)};
        psf::Mat3 k{};
        for (std::size_t i = 0; i < 3; ++i)
          for (std::size_t j = 0; j < 3; ++j) k[i][j] = ((i == j ? 1.0 : 0.0) - n[i] * n[j]) / r;
        const psf::CurvedEdge model = psf::curved_edge(n, k, s2, tilt_deg < 45 ? 0 : 2);
        const double sn = std::sqrt(model.normal_variance);
        std::vector<double> d, exact, modelled;
        double worst = 0;
        for (int i = -40; i <= 40; ++i) {
          const double u = 4 * sn * i / 40.0;
          d.push_back(u);
          exact.push_back(
              blurred_ball({(r + u) * n[0], 0, (r + u) * n[2]}, r, s2, tilt_deg < 45 ? 0 : 2));
          modelled.push_back(model.at_depth(-u).f);
          worst = std::max(worst, std::abs(exact.back() - modelled.back()));
        }
        const std::string where = "sz " + std::to_string(std::sqrt(s2[2])) + " r " +
                                  std::to_string(r) + " tilt " + std::to_string(tilt_deg);
        EXPECT_LT(worst, blur.pointwise) << where << ": the model's profile is off by " << worst;
        const auto [shift, var] = fit_step(d, exact, model.normal_variance);
        const auto [model_shift, model_var] = fit_step(d, modelled, model.normal_variance);
        EXPECT_NEAR(model_var / model.normal_variance, var / model.normal_variance, blur.width)
            << where << ": the curvature adds " << 100 * (var / model.normal_variance - 1)
            << " % of the variance, the model " << 100 * (model_var / model.normal_variance - 1)
            << " %";
        EXPECT_NEAR(model_shift, shift, blur.half * sn) << where;
        // The half-maximum: where the exact profile crosses 1/2 (u = -shift()).
        for (std::size_t i = 0; i + 1 < d.size(); ++i) {
          if ((exact[i] - 0.5) * (exact[i + 1] - 0.5) > 0) continue;
          const double half =
              d[i] + (0.5 - exact[i]) / (exact[i + 1] - exact[i]) * (d[i + 1] - d[i]);
          EXPECT_NEAR(-half, model.shift(), blur.half * sn) << where;
        }
      }
    }
}

// P(X + 1/2 (a X + eta)^T K (a X + eta) < c) for the paraboloid itself (any
// shape operator, any normal): eta on a trapezoid grid over its tangential
// covariance, the quadratic in X solved exactly for each.
double paraboloid_profile(const psf::Vec3& n, const psf::Mat3& k, const psf::Vec3& s2, double c) {
  psf::Vec3 sigma_n{}, u{};
  for (std::size_t i = 0; i < 3; ++i) sigma_n[i] = s2[i] * n[i];
  const double sn2 = sigma_n[0] * n[0] + sigma_n[1] * n[1] + sigma_n[2] * n[2];
  for (std::size_t i = 0; i < 3; ++i) u[i] = sigma_n[i] - n[i] * sn2;
  // A tangent basis and C_t in it, then its Cholesky factor.
  psf::Vec3 b1{-n[1], n[0], 0};
  if (std::abs(n[2]) > 0.9) b1 = {0, -n[2], n[1]};
  const double l = std::sqrt(b1[0] * b1[0] + b1[1] * b1[1] + b1[2] * b1[2]);
  for (double& x : b1) x /= l;
  const psf::Vec3 b2{n[1] * b1[2] - n[2] * b1[1], n[2] * b1[0] - n[0] * b1[2], n[0] * b1[1] - n[1] * b1[0]};
  auto cov = [&](const psf::Vec3& p, const psf::Vec3& q) {
    double pq = 0, pu = 0, qu = 0;
    for (std::size_t i = 0; i < 3; ++i) pq += p[i] * s2[i] * q[i], pu += p[i] * u[i], qu += q[i] * u[i];
    return pq - pu * qu / sn2;  // p, q tangential: p^T P Sigma P q - (p.u)(q.u) / sigma_n^2
  };
  const double c11 = cov(b1, b1), c12 = cov(b1, b2), c22 = cov(b2, b2);
  const double l11 = std::sqrt(c11), l21 = c12 / l11, l22 = std::sqrt(std::max(c22 - l21 * l21, 0.0));
  auto quad = [&](const psf::Vec3& p, const psf::Vec3& q) {
    double acc = 0;
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 3; ++j) acc += p[i] * k[i][j] * q[j];
    return acc;
  };
  psf::Vec3 a{};
  for (std::size_t i = 0; i < 3; ++i) a[i] = u[i] / sn2;
  const double alpha = quad(a, a), sn = std::sqrt(sn2);
  const int m = 96;
  double sum = 0, weights = 0;
  for (int i = 0; i <= m; ++i) {
    const double x1 = -6 + 12.0 * i / m;
    for (int j = 0; j <= m; ++j) {
      const double x2 = -6 + 12.0 * j / m;
      const double w = std::exp(-0.5 * (x1 * x1 + x2 * x2));
      const double e1 = l11 * x1, e2 = l21 * x1 + l22 * x2;
      psf::Vec3 eta{};
      for (std::size_t q = 0; q < 3; ++q) eta[q] = e1 * b1[q] + e2 * b2[q];
      // 1/2 alpha X^2 + (1 + a^T K eta) X + 1/2 eta^T K eta - c < 0
      const double qa = 0.5 * alpha, qb = 1 + quad(a, eta), qc = 0.5 * quad(eta, eta) - c;
      double p = 0;
      if (std::abs(qa) < 1e-12) {
        p = normal_cdf(-qc / qb / sn);
      } else {
        const double disc = qb * qb - 4 * qa * qc;
        if (disc <= 0) {
          p = qa > 0 ? 0 : 1;
        } else {
          const double r1 = (-qb - std::sqrt(disc)) / (2 * qa), r2 = (-qb + std::sqrt(disc)) / (2 * qa);
          const double lo = std::min(r1, r2), hi = std::max(r1, r2);
          p = qa > 0 ? normal_cdf(hi / sn) - normal_cdf(lo / sn) : 1 - (normal_cdf(hi / sn) - normal_cdf(lo / sn));
        }
      }
      sum += w * p;
      weights += w;
    }
  }
  return sum / weights;
}

// Anisotropic shape operators (an ellipsoid's, not a ball's) and tilted
// normals: the model's profile against the paraboloid's, pointwise.
TEST(PsfCurvedEdge, ProfileOfAnAnisotropicParaboloid) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  const psf::Vec3 s2{0.11 * 0.11, 0.11 * 0.11, 0.35 * 0.35};
  for (int trial = 0; trial < 8; ++trial) {
    const int axis = trial % 2 == 0 ? 0 : 2;  // normals near x (lateral) or near z (axial)
    psf::Vec3 n{0.25 * g(rng), 0.25 * g(rng), 0.25 * g(rng)};
    n[std::size_t(axis)] = 1;
    const double norm = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& x : n) x /= norm;
    // K = P A P, A symmetric with curvatures about 1/3 um^-1 and spread.
    psf::Mat3 a{}, k{};
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j <= i; ++j) a[i][j] = a[j][i] = 0.15 * g(rng) + (i == j ? 0.33 : 0.0);
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 3; ++j) {
        double acc = 0;
        for (std::size_t p = 0; p < 3; ++p)
          for (std::size_t q = 0; q < 3; ++q)
            acc += ((i == p ? 1.0 : 0.0) - n[i] * n[p]) * a[p][q] * ((q == j ? 1.0 : 0.0) - n[q] * n[j]);
        k[i][j] = acc;
      }
    const psf::CurvedEdge model = psf::curved_edge(n, k, s2, axis);
    const double sn = std::sqrt(model.normal_variance);
    double worst = 0;
    for (int i = -16; i <= 16; ++i) {
      const double c = 0.25 * sn * i;
      worst = std::max(worst, std::abs(model.at_depth(c).f - paraboloid_profile(n, k, s2, c)));
    }
    EXPECT_LT(worst, 0.004) << "trial " << trial << " (quadrature " << model.quadrature << ")";
  }
}

}  // namespace
}  // namespace pinhole::processing
