// The step contrast's pieces against analytic cases: the mean step g(r), the
// curvature reduction against numerically blurred balls and cylinders under
// an anisotropic blur, the smoothed noise's statistics against their
// continuous limit, and the accumulator on planar edges with and without
// white noise (docs/measurement.md, "The step contrast").

#include "threshold/step_contrast.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>

#include "filters/slice_smoother.hpp"

namespace pinhole::processing::threshold {
namespace {

double Phi(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }
double phi(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi); }

TEST(StepContrast, MeanStepIsTheOffsetAverageOfTheBlurredStep) {
  EXPECT_NEAR(mean_step(1e-6), phi(0) * 1e-6, 1e-12);
  // With excess kurtosis k the profile is Phi - k / 24 phi He_3 (Edgeworth).
  for (double r : {0.3, 0.8}) {
    const double k = -0.4;
    auto profile = [&](double x) { return Phi(x) - k / 24 * phi(x) * (x * x * x - 3 * x); };
    const int n = 20000;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double x = -r + (i + 0.5) * r / n;
      sum += profile(x + r) - profile(x);
    }
    EXPECT_NEAR(mean_step(r, k), sum / n, 1e-8) << r;
  }
  for (double r : {0.05, 0.3, 0.8, 2.0}) {
    // (1/r) int_{-r}^{0} Phi(x + r) - Phi(x) dx by the midpoint rule.
    const int n = 20000;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double x = -r + (i + 0.5) * r / n;
      sum += Phi(x + r) - Phi(x);
    }
    EXPECT_NEAR(mean_step(r), sum / n, 1e-8) << r;
  }
}

TEST(StepContrast, CurvatureReductionOfAnIsotropicallyBlurredBall) {
  const double sigma = 0.3, r = 2.0;
  std::array<std::array<double, 3>, 3> k{};
  k[0][0] = k[1][1] = 1 / r;
  EXPECT_NEAR(curvature_reduction({0, 0, 1}, k, {sigma * sigma, sigma * sigma, sigma * sigma}),
              sigma * sigma / (2 * r * r), 1e-15);
}

// The gradient at the half-maximum along the outward normal n (in the x-z
// plane) of a ball (cylinder = false) of radius R centred at 0, or of a
// cylinder of radius R along y, blurred by diag(s2), relative to the planar
// phi(0) / sigma_n: 1 - rho.
double relative_gradient(bool cylinder, double radius, const std::array<double, 3>& s2_in, double theta) {
  double nx = std::sin(theta), nz = std::cos(theta);
  std::array<double, 3> s2 = s2_in;
  // Integrate analytically along the axis nearest the normal (x): swap x and z.
  if (std::abs(nz) > std::abs(nx)) {
    std::swap(nx, nz);
    std::swap(s2[0], s2[2]);
  }
  const double sx = std::sqrt(s2[0]), sy = std::sqrt(s2[1]), sz = std::sqrt(s2[2]);
  // s at p = (R + u) n: inside iff (p + e) within the object; e_x analytically.
  const int m = cylinder ? 1 : 161, mz = 161;
  const double span = 7.5;
  auto value = [&](double u) {
    const double px = (radius + u) * nx, pz = (radius + u) * nz;
    double total = 0, wsum = 0;
    for (int a = 0; a < m; ++a) {
      const double ey = cylinder ? 0 : sy * (-span + 2 * span * a / (m - 1));
      const double wy = cylinder ? 1 : phi(ey / sy);
      for (int b = 0; b < mz; ++b) {
        const double ez = sz * (-span + 2 * span * b / (mz - 1));
        const double w = wy * phi(ez / sz);
        const double q2 = radius * radius - ey * ey - (pz + ez) * (pz + ez);
        if (q2 > 0) {
          const double q = std::sqrt(q2);
          total += w * (Phi((q - px) / sx) - Phi((-q - px) / sx));
        }
        wsum += w;
      }
    }
    return total / wsum;
  };
  double lo = -6 * sx, hi = 6 * sx;  // value(lo) > 1/2 > value(hi)
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (value(mid) > 0.5 ? lo : hi) = mid;
  }
  const double u = 0.5 * (lo + hi), du = 1e-3 * sx;
  const double gradient = (value(u - du) - value(u + du)) / (2 * du);
  const double sn = std::sqrt(nx * nx * s2[0] + nz * nz * s2[2]);
  return gradient * sn / phi(0);
}

TEST(StepContrast, CurvatureReductionAgainstBlurredBallsAndCylinders) {
  // Anisotropic (axial sigma 2.3 x the lateral, as a confocal PSF with the
  // smoothing), R = 4 um: rho ~ 0.1 - 1 %, the third order ~ sigma / R of it.
  const std::array<double, 3> s2{0.15 * 0.15, 0.15 * 0.15, 0.35 * 0.35};
  const double radius = 4;
  for (bool cylinder : {false, true}) {
    for (double theta_deg : {0.0, 30.0, 60.0, 90.0}) {
      const double theta = theta_deg * std::numbers::pi / 180;
      const std::array<double, 3> n{std::sin(theta), 0, std::cos(theta)};
      std::array<std::array<double, 3>, 3> k{};
      const std::array<double, 3> t{std::cos(theta), 0, -std::sin(theta)};  // curved tangent
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          k[i][j] = t[i] * t[j] / radius;
          if (!cylinder && i == 1 && j == 1) k[i][j] += 1 / radius;
        }
      }
      const double rho = curvature_reduction(n, k, s2);
      const double measured = 1 - relative_gradient(cylinder, radius, s2, theta);
      EXPECT_NEAR(measured, rho, 0.12 * std::abs(rho) + 2e-5)
          << (cylinder ? "cylinder" : "ball") << " at " << theta_deg << " deg";
      if (!cylinder && theta_deg == 90) {
        // The ball's formula sigma_n^2 H^2 / 2 is off by an order of magnitude here.
        const double sn2 = s2[0];
        EXPECT_GT(rho, 5 * 0.5 * sn2 / (radius * radius));
      }
    }
  }
}

TEST(StepContrast, NoiseStatisticsApproachTheContinuousLimit) {
  // Kernels of sigma = 4 voxels: the continuous formulas hold.
  const double sigma = 4, h = 1, v = 9;
  std::vector<double> w = uniform_z_weights(sigma, h);
  double wsum = 0;
  for (double x : w) wsum += x;
  ASSERT_NEAR(wsum, 1, 1e-12);
  const StepNoise sn = step_noise(v, {w, w, w}, {h, h, h});
  // Per axis sum w^2 (the continuous h / (2 sqrt(pi) sigma) to 0.4 %: the 3 sigma cut).
  double var1 = 0;
  for (double x : w) var1 += x * x;
  EXPECT_NEAR(var1, h / (2 * std::sqrt(std::numbers::pi) * sigma), 0.005 * var1);
  const double var_s = v * var1 * var1 * var1;
  // The smoothed noise's correlation at lag m voxels: exp(-m^2 h^2 / (4 sigma^2)).
  auto rho = [&](int m) { return std::exp(-m * m * h * h / (4 * sigma * sigma)); };
  const double along = var_s * (4 + 2 * rho(1) - 4 * rho(2) - 2 * rho(3)) / (16 * h * h);
  const double across = 0.5 * var_s * 2 * (1 - rho(2)) / (4 * h * h) * (1 + rho(1));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sn.step_variance[i], 2 * var_s * (1 - rho(1)), 0.01 * 2 * var_s * (1 - rho(1))) << i;
    EXPECT_NEAR(sn.gradient_step_covariance[i], var_s * (1 - rho(2)) / (2 * h), 0.01 * var_s * (1 - rho(2)) / (2 * h));
    for (int j = 0; j < 3; ++j) {
      const double expected = i == j ? along : across;
      EXPECT_NEAR(sn.gradient_variance[i][j], expected, 0.01 * expected) << i << " " << j;
      // Both near the continuous gradient variance var_s / (2 sigma^2).
      EXPECT_NEAR(sn.gradient_variance[i][j], var_s / (2 * sigma * sigma), 0.06 * var_s / (2 * sigma * sigma));
    }
  }
  // A sampled Gaussian of sigma 4 voxels, not cut, has (nearly) no fourth
  // cumulant (the 3 sigma cut of the smoother gives it -0.13 sigma^4); three
  // taps of weights 1/4 1/2 1/4: m4 - 3 m2^2 = 1/2 - 3/4.
  std::vector<double> wide;
  double wide_sum = 0;
  for (int j = -40; j <= 40; ++j) wide_sum += wide.emplace_back(std::exp(-0.5 * j * j / (sigma * sigma)));
  for (double& x : wide) x /= wide_sum;
  EXPECT_NEAR(fourth_cumulant(wide, h), 0, 1e-6);
  EXPECT_NEAR(fourth_cumulant(w, h) / std::pow(sigma, 4), -0.128, 0.01);
  EXPECT_NEAR(fourth_cumulant({0.25, 0.5, 0.25}, 2.0), (0.5 - 0.75) * 16, 1e-12);
}

// A tilted planar edge B + C Phi(-(n.x - d) / sigma_n) under the blur
// diag(psf2), plus white Gaussian noise of sd `noise`, smoothed by the
// measurer's smoother (sigma 0.25 um) and fed to the accumulator.
struct PlaneCase {
  double noise = 0;
  bool noise_terms = true;
  int bins = 4096;
  std::uint64_t seed = 1;
  bool kurtosis = true;
};

double plane_contrast(const PlaneCase& pc, double c0) {
  const int w = 72, h = 72, d = 56;
  const double px = 0.1946, dz = 0.2622, b = 10, c = 240;
  const std::array<double, 3> psf2{0.11 * 0.11, 0.11 * 0.11, 0.3 * 0.3};
  const std::array<double, 3> sg{0.25, 0.25, 0.25};
  std::array<double, 3> n{0.5, 0.3, 0.8};
  const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (double& x : n) x /= nn;
  const double sn = std::sqrt(n[0] * n[0] * psf2[0] + n[1] * n[1] * psf2[1] + n[2] * n[2] * psf2[2]);
  const double offset = 0.5 * (n[0] * w * px + n[1] * h * px + n[2] * d * dz);
  filters::SliceSmoother sm(w, h, d, px, px, sg);
  StepSettings s;
  s.width = w;
  s.height = h;
  s.pixel_x_um = s.pixel_y_um = px;
  s.blur_variance_um2 = {psf2[0] + sm.variance_x_um2(), psf2[1] + sm.variance_y_um2(), psf2[2]};
  if (pc.kurtosis) {
    s.fourth_cumulant_um4 = {fourth_cumulant(sm.kernel_x(), px), fourth_cumulant(sm.kernel_y(), px),
                             fourth_cumulant(uniform_z_weights(sg[2], dz), dz)};
  }
  if (pc.noise > 0 && pc.noise_terms) {
    s.noise = step_noise(pc.noise * pc.noise, {sm.kernel_x(), sm.kernel_y(), uniform_z_weights(sg[2], dz)},
                         {px, px, dz});
    s.provisional_contrast = c0;
  }
  s.level_lo = b + 0.5 * c0 - c0 / 8;
  s.level_hi = b + 0.5 * c0 + c0 / 8;
  s.bins = pc.bins;
  StepAccumulator acc(s);
  std::mt19937_64 rng(pc.seed);
  std::normal_distribution<double> gauss(0, 1);
  std::size_t held = 0;
  for (int k = 0; k < d; ++k) {
    std::vector<float> v(std::size_t(w) * h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double u = n[0] * x * px + n[1] * y * px + n[2] * k * dz - offset;
        v[std::size_t(y) * w + x] = float(b + c * Phi(-u / sn) + pc.noise * gauss(rng));
      }
    }
    for (int f : sm.add(k, k * dz, std::move(v))) {
      std::vector<float> smoothed = sm.take(f);  // before its z variance, which take() computes
      std::vector<float> spare = acc.add(f * dz, sm.variance_z_um2(f), std::move(smoothed));
      sm.recycle(spare);
      held = std::max(held, acc.slices_held());
    }
  }
  EXPECT_LE(held, 4u);
  EXPECT_FALSE(acc.at(s.level_hi + 1).has_value());
  return acc.contrast(b, c0).value_or(NAN);
}

TEST(StepContrast, PlanarEdgeWithoutNoise) {
  // A point-sampled Gaussian edge: the smoother's discrete z kernel (sigma
  // 0.25 um on 0.2622 um slices, cut at 3 sigma) is flatter than a Gaussian,
  // so on this mostly axial normal the Gaussian model reads C 0.59 % low;
  // its fourth cumulant (first order, Edgeworth) leaves 0.23 %, part of it
  // the volume's borders (docs/measurement.md, "profile shape"; the measurer
  // keeps the Gaussian model, which the partial-volume phantoms read right).
  const double c = plane_contrast({}, 240 * 1.03);
  EXPECT_NEAR(c / 240, 1, 3e-3);
  PlaneCase flat;
  flat.kurtosis = false;
  const double gaussian = plane_contrast(flat, 240 * 1.03);
  EXPECT_LT(gaussian / 240, 0.995);
  EXPECT_GT(gaussian / 240, 0.99);
  // The bins' resolution does not matter at this level.
  PlaneCase fine;
  fine.bins = 65536;
  EXPECT_NEAR(plane_contrast(fine, 240 * 1.03) / c, 1, 2e-4);
}

TEST(StepContrast, PlanarEdgeWithWhiteNoise) {
  // sd 40 grey levels raw (~5 after smoothing): the steps alone read C high by
  // about v_d / (C g)^2; the two noise terms take it out. Against the same
  // plane without noise, means over seeds (the noise's own spread is ~0.15 %
  // per plane).
  const double clean = plane_contrast({}, 240);
  double raw = 0, corrected = 0;
  const int seeds = 6;
  for (int i = 0; i < seeds; ++i) {
    PlaneCase pc;
    pc.noise = 40;
    pc.seed = 11 + std::uint64_t(i);
    pc.noise_terms = false;
    raw += plane_contrast(pc, 240) / clean - 1;
    pc.noise_terms = true;
    corrected += plane_contrast(pc, 240) / clean - 1;
  }
  raw /= seeds;
  corrected /= seeds;
  std::printf("noise share of C: %+.3f %% without the terms, %+.3f %% with\n", 100 * raw, 100 * corrected);
  EXPECT_GT(raw, 0.004) << "the noise's share should show";
  EXPECT_NEAR(corrected, 0, 0.25 * raw);
}

}  // namespace
}  // namespace pinhole::processing::threshold

namespace pinhole::processing::threshold {
namespace {

// A stack of Gaussian blobs (sigma_um) of peak c over a background b, pixel px
// and z step dz (um); centres in um.
std::vector<std::vector<float>> blob_stack(int w, int h, int d, double px, double dz, double b, double c,
                                           const std::vector<std::array<double, 3>>& centres, double sigma_um) {
  std::vector<std::vector<float>> stack;
  for (int k = 0; k < d; ++k) {
    std::vector<float> v(std::size_t(w) * h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        double f = b;
        for (const auto& q : centres) {
          const double r2 = std::pow(x * px - q[0], 2) + std::pow(y * px - q[1], 2) + std::pow(k * dz - q[2], 2);
          f += c * std::exp(-r2 / (2 * sigma_um * sigma_um));
        }
        v[std::size_t(y) * w + x] = float(f);
      }
    }
    stack.push_back(std::move(v));
  }
  return stack;
}

// The accumulator for blob_stack(): a window of +-c/8 around the half-maximum, 64 bins.
StepSettings blob_settings(int w, int h, double px, double b, double c) {
  StepSettings s;
  s.width = w;
  s.height = h;
  s.pixel_x_um = s.pixel_y_um = px;
  s.blur_variance_um2 = {0.04, 0.04, 0.09};
  s.level_lo = b + 0.5 * c - c / 8;
  s.level_hi = b + 0.5 * c + c / 8;
  s.bins = 64;
  return s;
}

// Per-object attribution: two blobs, the edges crossing the attribution level
// summed per 2-D component. The components' sums add up to the channel's at
// that level (the same edges), and each component's anchor is its brightest
// pixel, on its own blob.
TEST(StepContrast, ComponentsShareOutTheEdgesCrossingTheAttributionLevel) {
  const int w = 40, h = 20, d = 16;
  const double px = 0.2, dz = 0.25, b = 10, c = 240;
  StepSettings s = blob_settings(w, h, px, b, c);
  // A bin centre: at() then counts exactly the edges that attribution does.
  const double width = (s.level_hi - s.level_lo) / s.bins, level = s.level_lo + 32.5 * width;
  s.attribute_level = level;
  StepAccumulator acc(s);
  const auto stack = blob_stack(w, h, d, px, dz, b, c, {{2.0, 2.0, 2.0}, {6.0, 2.1, 1.9}}, 0.8);
  for (int k = 0; k < d; ++k) acc.add(k * dz, 0.0, stack[std::size_t(k)]);
  const std::vector<ComponentSteps> parts = acc.components();
  ASSERT_FALSE(parts.empty());
  StepSums total, left, right;
  int last_slice = -1;
  for (const ComponentSteps& p : parts) {
    EXPECT_GE(p.slice, last_slice);  // slice by slice
    last_slice = p.slice;
    total.add(p.sums);
    const double x_um = double(p.anchor % std::size_t(w)) * px;
    (x_um < 4.0 ? left : right).add(p.sums);
    // The anchor is the brightest pixel of its component: near its blob's centre.
    const double y_um = double(p.anchor / std::size_t(w)) * px;
    EXPECT_LT(std::min(std::abs(x_um - 2.0), std::abs(x_um - 6.0)), 0.21);
    EXPECT_LT(std::abs(y_um - 2.05), 0.21);
  }
  const auto all = acc.at(level);
  ASSERT_TRUE(all.has_value());
  EXPECT_EQ(total.edges, all->edges);
  EXPECT_NEAR(total.steps, all->steps, 1e-9 * all->steps);
  EXPECT_NEAR(total.expected, all->expected, 1e-9 * all->expected);
  // The two blobs are alike: about half the edges each.
  EXPECT_GT(left.edges, 0.4 * total.edges);
  EXPECT_GT(right.edges, 0.4 * total.edges);
}

// With its rows' sides given, the accumulator reads no row but those
// rows_read() names: every other row filled with random values inside the
// window (which would add edges, and change derivatives, if read) gives the
// same bits, sums and components.
void expect_only_rows_read_are_read(const std::vector<std::vector<float>>& stack, const StepSettings& s,
                                    double dz) {
  const int w = s.width, h = s.height, d = int(stack.size());
  const float inside = float(0.5 * (s.level_lo + s.level_hi));
  std::mt19937 garbage(3);
  std::uniform_real_distribution<float> in_window(float(s.level_lo), float(s.level_hi));
  StepAccumulator whole(s), parts(s);
  std::vector<RowSides> sides;
  for (const auto& v : stack) {
    std::vector<float> lo(std::size_t(h), INFINITY), hi(std::size_t(h), -INFINITY);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        lo[std::size_t(y)] = std::min(lo[std::size_t(y)], v[std::size_t(y) * w + x]);
        hi[std::size_t(y)] = std::max(hi[std::size_t(y)], v[std::size_t(y) * w + x]);
      }
    }
    sides.push_back(parts.row_sides(lo.data(), hi.data()));
  }
  auto sides_of = [&](int i) { return i >= 0 && i < d ? &sides[std::size_t(i)] : nullptr; };
  std::size_t rows = 0, kept = 0;
  std::vector<std::uint8_t> read;
  for (int k = 0; k < d; ++k) {
    whole.add(k * dz, 0.0, stack[std::size_t(k)]);
    parts.rows_read(k, sides_of, read);
    std::vector<float> v = stack[std::size_t(k)];
    for (int y = 0; y < h; ++y) {
      ++rows;
      if (read[std::size_t(y)]) {
        ++kept;
      } else {
        for (int x = 0; x < w; ++x) v[std::size_t(y) * w + x] = in_window(garbage);
      }
    }
    parts.add(k * dz, 0.0, std::move(v), sides[std::size_t(k)]);
  }
  EXPECT_LT(kept, rows * 3 / 4) << "the test needs rows that are not read";
  const double level = s.attribute_level.value_or(inside);
  const auto a = whole.at(level), p = parts.at(level);
  ASSERT_TRUE(a && p);
  ASSERT_GT(a->edges, 0);
  EXPECT_EQ(std::memcmp(&*a, &*p, sizeof(StepSums)), 0);
  const auto ca = whole.components(), cp = parts.components();
  ASSERT_EQ(ca.size(), cp.size());
  for (std::size_t i = 0; i < ca.size(); ++i) {
    EXPECT_EQ(ca[i].slice, cp[i].slice);
    EXPECT_EQ(ca[i].anchor, cp[i].anchor);
    EXPECT_EQ(std::memcmp(&ca[i].sums, &cp[i].sums, sizeof(StepSums)), 0);
  }
}

TEST(StepContrast, RowsReadAreAllTheAccumulatorReads) {
  const int w = 40, h = 48, d = 18;
  const double px = 0.2, dz = 0.25, b = 10, c = 240;
  StepSettings s = blob_settings(w, h, px, b, c);
  {
    SCOPED_TRACE("two blobs, attributed");
    s.attribute_level = b + 0.5 * c;
    expect_only_rows_read_are_read(blob_stack(w, h, d, px, dz, b, c, {{2.0, 2.0, 1.5}, {5.5, 6.5, 2.6}}, 0.7), s,
                                   dz);
  }
  for (bool attributed : {false, true}) {
    SCOPED_TRACE(attributed ? "scattered rows, attributed" : "scattered rows");
    // Rows of background and a few rows, different in each slice, of values
    // across the window: z edges between them with no in-plane edge near.
    s.attribute_level.reset();
    if (attributed) s.attribute_level = b + 0.5 * c;
    std::mt19937 rng(11);
    std::vector<std::vector<float>> stack;
    for (int k = 0; k < d; ++k) {
      std::vector<float> v(std::size_t(w) * h, float(b));
      for (int y = 1; y + 1 < h; ++y) {
        if (rng() % 40 != 0) continue;
        for (int x = 0; x < w; ++x) v[std::size_t(y) * w + x] = float(b + c * double(rng() % 1000) / 999.0);
      }
      stack.push_back(std::move(v));
    }
    expect_only_rows_read_are_read(stack, s, dz);
  }
}

}  // namespace
}  // namespace pinhole::processing::threshold
