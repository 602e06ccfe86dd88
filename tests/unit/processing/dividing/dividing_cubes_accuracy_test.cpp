// Dividing cubes against analytic truth on the report's voxels (0.1946 x
// 0.1946 x 0.2622 um): the volume converges as the smallest cube shrinks, the
// area does not (it tends to the exposed-face limit, 1.5 times a ball's area)
// and follows the orientation. The tables of docs/measurement.md come from
// accuracy/dividing_cubes_study_test.cpp.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "support/dividing_study_cases.hpp"

namespace pinhole::processing {
namespace {

using testing::DividingErrors;

struct Measured {
  testing::DividingCase c;
  testing::Phantom phantom;
  std::vector<DividingErrors> at;  // per level 0..4
};

const std::vector<Measured>& measured_cases() {
  static const std::vector<Measured> all = [] {
    std::vector<Measured> out;
    for (const auto& c : testing::dividing_cases()) {
      Measured m{c, testing::render(c.spec, {c.ellipsoid}), {}};
      for (int levels = 0; levels <= 4; ++levels) {
        m.at.push_back(testing::dividing_errors(m.phantom, c.ellipsoid, levels));
      }
      out.push_back(std::move(m));
    }
    return out;
  }();
  return all;
}

TEST(DividingCubesAccuracy, VolumeConvergesAsTheCubesShrink) {
  // The part of the error the cube size makes: the distance to level 4's
  // volume. Measured RMS over the 8 cases: 0.35 % at level 0, 0.02 % at 2,
  // 0.007 % at 3.
  double rms[4] = {};
  for (const Measured& m : measured_cases()) {
    for (int levels = 0; levels < 4; ++levels) {
      const double d = 100 * (m.at[levels].volume_um3 / m.at[4].volume_um3 - 1);
      rms[levels] += d * d / double(measured_cases().size());
    }
  }
  for (double& r : rms) r = std::sqrt(r);
  std::cout << "RMS of the volume's distance to level 4, levels 0..3: " << rms[0] << ", " << rms[1]
            << ", " << rms[2] << ", " << rms[3] << " %\n";
  EXPECT_GT(rms[0], 0.1);  // level 0 is coarse: its cubes are whole voxels
  EXPECT_LT(rms[2] * 8, rms[0]);
  EXPECT_LT(rms[3] * 20, rms[0]);
}

TEST(DividingCubesAccuracy, VolumeAtLevelFourMatchesTruthAndTheSampledSurface) {
  // What is left at level 4 is the sampled level surface's own bias (the half
  // maximum of a partial-volume edge lies inside a curved surface), the same
  // for marching cubes: measured -0.29 to -0.86 % (marching cubes -0.32 to
  // -0.94 %, within 0.09 % of it). Level 0 adds the cubes' own error.
  double mean_l0 = 0, mean_l4 = 0;
  for (const Measured& m : measured_cases()) {
    ASSERT_EQ(m.at[4].objects, 1);
    const double truth = testing::ellipsoid_volume(m.c.ellipsoid.semi_axes_um);
    EXPECT_LT(std::abs(m.at[4].volume_pct), 1.0) << m.c.ellipsoid.semi_axes_um[0];
    MeasureSettings mc;
    mc.iso = 130;
    mc.prefilter = Prefilter::None;
    const double marching = testing::measure(m.phantom, mc).objects.at(0).volume_um3;
    EXPECT_LT(std::abs(m.at[4].volume_um3 - marching) / truth, 0.0015)
        << m.c.ellipsoid.semi_axes_um[0];
    mean_l0 += std::abs(m.at[0].volume_pct) / double(measured_cases().size());
    mean_l4 += std::abs(m.at[4].volume_pct) / double(measured_cases().size());
  }
  std::cout << "mean |volume error| level 0 " << mean_l0 << " %, level 4 " << mean_l4 << " %\n";
  EXPECT_LT(mean_l4, 0.8 * mean_l0);
}

TEST(DividingCubesAccuracy, AreaStaysAtTheExposedFaceLimitAtEverySize) {
  for (const Measured& m : measured_cases()) {
    const auto& axes = m.c.ellipsoid.semi_axes_um;
    const bool ball = axes[0] == axes[1] && axes[1] == axes[2];
    for (int levels = 0; levels <= 4; ++levels) {
      const DividingErrors& e = m.at[levels];
      // Measured within -0.87 % of the limit (level 0) and -0.64 % (levels 1..4).
      EXPECT_LT(std::abs(e.area_vs_limit_pct), 1.5) << axes[0] << " levels " << levels;
      // Biased high by about half, however small the cubes.
      EXPECT_GT(e.area_pct, 45.0) << axes[0] << " levels " << levels;
      if (ball && levels >= 1) {
        EXPECT_NEAR(e.area_pct, 50.0, 1.5) << axes[0] << " levels " << levels;
      }
    }
    // Sixteen times smaller cubes, the same error.
    EXPECT_LT(std::abs(m.at[4].area_pct - m.at[0].area_pct), 2.0) << axes[0];
  }
}

TEST(DividingCubesAccuracy, AreaFollowsTheOrientationVolumeDoesNot) {
  std::mt19937_64 rng(12);
  double lo = 1e9, hi = -1e9, v_lo = 1e9, v_hi = -1e9;
  for (const auto& o : testing::oblate_orientations()) {
    const testing::DividingCase c = testing::dividing_case(testing::oblate(o.rotation), rng);
    const DividingErrors e =
        testing::dividing_errors(testing::render(c.spec, {c.ellipsoid}), c.ellipsoid, 3);
    ASSERT_EQ(e.objects, 1) << o.name;
    // The limit predicts each orientation: measured within -0.75 %.
    EXPECT_LT(std::abs(e.area_vs_limit_pct), 1.5) << o.name;
    lo = std::min(lo, e.area_pct), hi = std::max(hi, e.area_pct);
    v_lo = std::min(v_lo, e.volume_pct), v_hi = std::max(v_hi, e.volume_pct);
  }
  // Area about +38 % with the flat faces along an axis, +57 % facing (1, 1, 1);
  // the volume within 0.1 % over the same turns (the study's level 4 rows).
  EXPECT_GT(hi - lo, 15.0);
  EXPECT_LT(v_hi - v_lo, 0.4);
  EXPECT_LT(std::max(std::abs(v_lo), std::abs(v_hi)), 1.3);
}

}  // namespace
}  // namespace pinhole::processing
