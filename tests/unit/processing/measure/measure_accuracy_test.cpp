// Accuracy against analytic phantoms (noise-free, partial volume and mild
// blur): the step-1 bounds. The full worst-case sweeps live in the `accuracy`
// label.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::PhantomSpec;

struct Errors {
  double volume_pct, area_pct;
};

Errors measure_one(const PhantomSpec& spec, const Ellipsoid& e, MeasureSettings settings) {
  const auto ph = testing::render(spec, {e});
  const auto r = testing::measure(ph, settings);
  EXPECT_EQ(r.objects.size(), 1u);
  if (r.objects.empty()) return {100, 100};
  const double v = testing::ellipsoid_volume(e.semi_axes_um);
  const double a = testing::ellipsoid_area(e.semi_axes_um);
  return {100 * (r.objects[0].volume_um3 / v - 1), 100 * (r.objects[0].area_um2 / a - 1)};
}

TEST(EllipsoidTruth, AreaMatchesKnownValues) {
  EXPECT_NEAR(testing::ellipsoid_area({1, 1, 1}), 4 * std::numbers::pi, 1e-12);
  // Prolate spheroid a = 2, b = c = 1: 2 pi b^2 (1 + a / (b e) asin e).
  const double e = std::sqrt(1 - 0.25);
  EXPECT_NEAR(testing::ellipsoid_area({2, 1, 1}),
              2 * std::numbers::pi * (1 + 2 / e * std::asin(e)), 1e-9);
  // Oblate a = b = 2, c = 1: 2 pi a^2 (1 + (1 - e^2) / e atanh e), e^2 = 1 - c^2 / a^2.
  const double eo = std::sqrt(1 - 0.25);
  EXPECT_NEAR(testing::ellipsoid_area({2, 2, 1}),
              2 * std::numbers::pi * 4 * (1 + (1 - eo * eo) / eo * std::atanh(eo)), 1e-9);
}

TEST(MeasureAccuracy, BallsAndEllipsoidsWithinOnePercent) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  double worst_v = 0, worst_a = 0;
  for (int i = 0; i < 6; ++i) {
    PhantomSpec spec;
    spec.width = spec.height = 56;
    spec.depth = 44;
    spec.psf_sigma_xy_um = i % 2 ? 0.05 : 0.0;  // partial volume, or with a mild blur
    spec.psf_sigma_z_um = i % 2 ? 0.08 : 0.0;
    Ellipsoid e;
    e.center_um = {5.4 + jitter(rng) * 0.2, 5.4 + jitter(rng) * 0.2, 5.6 + jitter(rng) * 0.26};
    e.semi_axes_um = i < 2 ? std::array<double, 3>{3.5, 3.5, 3.5}
                           : std::array<double, 3>{4.0, 3.0, 2.4};
    e.rotation = testing::random_rotation(rng);
    MeasureSettings s;
    s.iso = 130;  // half-way between background 10 and plateau 250
    const Errors err = measure_one(spec, e, s);
    worst_v = std::max(worst_v, std::abs(err.volume_pct));
    worst_a = std::max(worst_a, std::abs(err.area_pct));
    EXPECT_LT(std::abs(err.volume_pct), 1.0) << i;
    EXPECT_LT(std::abs(err.area_pct), 1.0) << i;
  }
  std::cout << "worst |volume error| " << worst_v << " %, worst |area error| " << worst_a << " %\n";
}

// The report's verification specimen: a 15 um bead, 0.1946 x 0.1946 x 0.2622 um
// voxels, blurred by a confocal PSF (lateral FWHM 0.25 um, axial 0.70 um).
TEST(MeasureAccuracy, FifteenMicronBeadWithinTwoPercent) {
  PhantomSpec spec;
  spec.width = spec.height = 88;
  spec.depth = 66;
  const double fwhm = 2 * std::sqrt(2 * std::log(2.0));
  spec.psf_sigma_xy_um = 0.25 / fwhm;
  spec.psf_sigma_z_um = 0.70 / fwhm;
  Ellipsoid bead;
  bead.center_um = {8.5, 8.45, 8.6};
  bead.semi_axes_um = {7.5, 7.5, 7.5};
  for (MeasureSettings s : {MeasureSettings{}, [] {
                              MeasureSettings m;
                              m.iso = 130;
                              return m;
                            }()}) {
    const Errors err = measure_one(spec, bead, s);
    std::cout << "bead (iso " << (s.iso ? "130" : "auto") << "): volume " << err.volume_pct
              << " %, area " << err.area_pct << " % (truth 1767.15 um3, 706.86 um2)\n";
    EXPECT_LT(std::abs(err.volume_pct), 2.0);
    EXPECT_LT(std::abs(err.area_pct), 2.0);
  }
  EXPECT_NEAR(testing::ellipsoid_volume(bead.semi_axes_um), 1767.15, 0.01);
  EXPECT_NEAR(testing::ellipsoid_area(bead.semi_axes_um), 706.86, 0.01);
}

// The report's observation: midpoint vertices give more volume than exact ones.
TEST(MeasureAccuracy, MidpointVerticesGiveMoreVolumeThanExact) {
  PhantomSpec spec;
  spec.width = spec.height = 40;
  spec.depth = 32;
  Ellipsoid e;
  e.center_um = {3.9, 3.9, 4.2};
  e.semi_axes_um = {2.5, 2.5, 2.5};
  MeasureSettings exact, midpoint;
  exact.iso = midpoint.iso = 200;  // above half-max, where midpoints move outwards
  midpoint.vertices = VertexMode::Midpoint;
  const auto ph = testing::render(spec, {e});
  EXPECT_GT(testing::measure(ph, midpoint).objects.at(0).volume_um3,
            testing::measure(ph, exact).objects.at(0).volume_um3);
}

}  // namespace
}  // namespace pinhole::processing
