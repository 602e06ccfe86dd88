// The limits of the blur-bias correction (docs/measurement.md, "Limits of the
// correction"): the bounds themselves, then pure noise and isolated specks
// beside a real ball through the measurer's pipelines. Nothing large comes
// out of noise, no sphericity exceeds 1, and the ball reads what it reads alone.

#include "measure/correction_limits.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <numbers>
#include <optional>
#include <random>
#include <string>

#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

using mc::CorrectionLimits;
using testing::Ellipsoid;
using ::testing::HasSubstr;
using testing::Phantom;
using testing::PhantomSpec;

constexpr double kPi = std::numbers::pi;

// P(|X| < r) for a standard 3-D Gaussian X.
double ball_probability(double r) {
  return std::erf(r / std::sqrt(2.0)) - std::sqrt(2 / kPi) * r * std::exp(-r * r / 2);
}

TEST(CorrectionLimits, ReachIsTheRadiusThatKeepsHalfOfTheWidestGaussian) {
  const CorrectionLimits iso({0.04, 0.04, 0.04});
  EXPECT_NEAR(ball_probability(iso.reach_um() / 0.2), 0.5, 1e-7);
  // Anisotropic: the widest axis decides (a narrower one only keeps more).
  const CorrectionLimits confocal({0.01, 0.01, 0.09});
  EXPECT_NEAR(confocal.reach_um(), iso.reach_um() * 0.3 / 0.2, 1e-12);
}

CorrectionLimits::Surface ball_surface(double radius) {
  return {4 * kPi / 3 * std::pow(radius, 3),
          4 * kPi * radius * radius,
          {2 * radius, 2 * radius, 2 * radius}};
}

TEST(CorrectionLimits, BelowResolutionIsThinnerThanTwiceTheWidestSigma) {
  const CorrectionLimits limits({0.01, 0.01, 0.09});
  EXPECT_DOUBLE_EQ(limits.least_thickness_um(), 0.6);
  // A ball's mean thickness 3 V / A is its radius.
  EXPECT_FALSE(limits.below_resolution(ball_surface(0.601)));
  EXPECT_TRUE(limits.below_resolution(ball_surface(0.599)));
  EXPECT_FALSE(limits.below_resolution(ball_surface(1.0)));
  // The blur's half-maximum ellipsoid, (4 pi / 3) (2 ln 2)^(3/2) sigma_x sigma_y sigma_z,
  // the least an object's image at its own half maximum encloses: a ball of
  // that volume is thinner, so every body smaller is below resolution too.
  const double half_maximum = 4 * kPi / 3 * std::pow(2 * std::numbers::ln2, 1.5) * 0.1 * 0.1 * 0.3;
  EXPECT_TRUE(limits.below_resolution(ball_surface(std::cbrt(3 * half_maximum / (4 * kPi)))));
  // A noise sponge: 40 um3 in filaments of 300 um2; a flat speck.
  EXPECT_TRUE(limits.below_resolution({40, 300, {8, 8, 6}}));
  EXPECT_TRUE(limits.below_resolution({0.01, 0.2, {0.5, 0.5, 0.05}}));
  EXPECT_TRUE(limits.below_resolution({0, 0, {}}));
}

TEST(CorrectionLimits, ABallsBoundsAreItsParallelBalls) {
  const CorrectionLimits limits({0.01, 0.01, 0.06});
  const double r = limits.reach_um();
  for (double radius : {0.3, 1.0, 2.5, 7.5}) {
    const CorrectionLimits::Surface ball = ball_surface(radius);
    const auto v = limits.volume(ball);
    const auto a = limits.area(ball);
    EXPECT_NEAR(v.hi / (4 * kPi / 3 * std::pow(radius + r, 3)), 1.0, 1e-12) << radius;
    EXPECT_NEAR(a.hi / (4 * kPi * (radius + r) * (radius + r)), 1.0, 1e-12) << radius;
    EXPECT_DOUBLE_EQ(v.lo, std::max(0.0, ball.volume_um3 - ball.area_um2 * r)) << radius;
    // The least area is a ball's of the least volume.
    EXPECT_NEAR(a.lo, std::cbrt(36 * kPi * v.lo * v.lo), 1e-12) << radius;
  }
  // A flat body: its box widened by the reach is the tighter bound.
  const CorrectionLimits::Surface plate{0.001, 2.0, {1.0, 1.0, 0.001}};
  const double box = (1 + 2 * r) * (1 + 2 * r) * (0.001 + 2 * r);
  EXPECT_DOUBLE_EQ(limits.volume(plate).hi, box);
}

TEST(CorrectionLimits, AShellIsHeldWithinWhatItsBodyAllows) {
  const CorrectionLimits limits({0.01, 0.01, 0.09});
  const CorrectionLimits::Surface ball = ball_surface(2.0);
  const CorrectionLimits::Range v = limits.volume(ball);
  const double inside = 1.05 * ball.volume_um3;
  EXPECT_EQ(limits.held_volume(ball.volume_um3, ball, inside), inside);
  EXPECT_EQ(limits.held_volume(ball.volume_um3, ball, 1e3), v.hi);
  EXPECT_EQ(limits.held_volume(ball.volume_um3, ball, -5), v.lo);
  // A cavity's shell encloses negative volume; its body is the background it holds.
  EXPECT_EQ(limits.held_volume(-ball.volume_um3, ball, -inside), -inside);
  EXPECT_EQ(limits.held_volume(-ball.volume_um3, ball, -1e3), -v.hi);
  // Below resolution: its own volume, uncorrected.
  const CorrectionLimits::Surface speck = ball_surface(0.3);
  EXPECT_EQ(limits.held_volume(-speck.volume_um3, speck, -2.0), -speck.volume_um3);
  EXPECT_EQ(limits.held_volume(speck.volume_um3, speck, 2.0), speck.volume_um3);
}

// The test's own reach: the chi median times the widest blur, prefilter
// included at its nominal sigma, with room for its discrete kernel.
double test_reach(const MeasureSettings& s) {
  double widest = 0;
  for (int i = 0; i < 3; ++i) {
    double v = s.blur_sigma_um ? (*s.blur_sigma_um)[i] * (*s.blur_sigma_um)[i] : 0.0;
    if (s.prefilter == Prefilter::Gaussian3D) v += s.gaussian_sigma_um[i] * s.gaussian_sigma_um[i];
    widest = std::max(widest, v);
  }
  return 1.1 * 1.5381722 * std::sqrt(widest);
}

// Every object within what its uncorrected surface and the blur allow.
void expect_within_limits(const MeasurementResult& r, const MeasureSettings& s) {
  const double rho = test_reach(s);
  for (const ObjectMeasurement& o : r.objects) {
    SCOPED_TRACE(::testing::PrintToString(o));
    EXPECT_LE(o.sphericity, 1.0);
    const double v0 = o.volume_um3 - o.volume_correction_um3;
    const double a0 = o.area_um2 - o.area_correction_um2;
    double box = 1;
    for (int i = 0; i < 3; ++i) box *= o.bbox_max_um[i] - o.bbox_min_um[i] + 2 * rho;
    EXPECT_LE(o.enclosed_volume_um3, box);
    if (o.volume_um3 == o.enclosed_volume_um3 && v0 > 0) {  // one shell
      const double steiner =
          v0 + a0 * rho + a0 * a0 / (3 * v0) * rho * rho + 4 * kPi / 3 * rho * rho * rho;
      EXPECT_LE(o.volume_um3, steiner);
      EXPECT_LE(o.area_um2, a0 + 2 * a0 * a0 / (3 * v0) * rho + 4 * kPi * rho * rho);
    }
    if (o.below_resolution) {
      EXPECT_EQ(o.volume_correction_um3, 0.0);
      EXPECT_EQ(o.area_correction_um2, 0.0);
      EXPECT_EQ(o.iso, r.iso);
    }
  }
}

// The notes' confocal PSF, as phantom.hpp renders it.
constexpr double kPsfXy = 0.106, kPsfZ = 0.297;

struct Pipeline {
  std::string name;
  MeasureSettings settings;
};

// The default pipeline (gaussian-3d) with the auto iso and at a fixed level,
// each with and without the PSF known; and the raw surface at the level.
std::vector<Pipeline> pipelines(double level, const std::array<double, 3>& psf) {
  std::vector<Pipeline> out;
  for (bool known : {true, false}) {
    for (bool auto_iso : {true, false}) {
      MeasureSettings s;
      if (!auto_iso) s.iso = level;
      if (known) s.blur_sigma_um = psf;
      out.push_back({std::string("gaussian-3d, ") + (auto_iso ? "auto iso" : "fixed iso") +
                         (known ? ", blur known" : ""),
                     s});
    }
  }
  MeasureSettings raw;
  raw.prefilter = Prefilter::None;
  raw.iso = level;
  raw.blur_sigma_um = psf;
  out.push_back({"no prefilter, fixed iso, blur known", raw});
  return out;
}

// Photon noise alone: 8 bits at 20 photons in the plateau (the background
// about one photon), 16 bits at 200 (values finer than the 8-bit steps); the
// fixed levels about four deviations above the smoothed background and a few
// photons above the raw one.
struct NoiseCase {
  int bits;
  double photons, smoothed_level, raw_level;
};

TEST(CorrectionLimits, PureNoiseGivesNothingLarge) {
  int objects = 0, flagged = 0;
  double largest = 0, lowest_auto = 1e9;
  for (NoiseCase c : {NoiseCase{8, 20, 15, 40}, NoiseCase{16, 200, 11.6, 21}}) {
    for (std::uint64_t seed : {1, 2, 3}) {
      PhantomSpec spec;
      spec.width = spec.height = 64;
      spec.depth = 32;
      spec.psf_sigma_xy_um = kPsfXy;
      spec.psf_sigma_z_um = kPsfZ;
      spec.photons_at_plateau = c.photons;
      spec.excess_noise_factor = 1.2;
      spec.noise_seed = seed;
      spec.bits = c.bits;
      const Phantom ph = testing::render(spec, std::vector<testing::Ellipsoid>{});
      for (const Pipeline& p : pipelines(c.smoothed_level, ph.blur_sigma_um)) {
        MeasureSettings s = p.settings;
        if (s.prefilter == Prefilter::None) s.iso = c.raw_level;
        SCOPED_TRACE(std::to_string(c.bits) + " bits, seed " + std::to_string(seed) + ", " +
                     p.name);
        const MeasurementResult r = testing::measure(ph, s);
        if (!s.iso) lowest_auto = std::min(lowest_auto, r.iso);
        expect_within_limits(r, s);
        for (const ObjectMeasurement& o : r.objects) {
          EXPECT_TRUE(o.below_resolution || o.volume_um3 < 10) << o;
          ++objects;
          flagged += o.below_resolution ? 1 : 0;
          largest = std::max(largest, o.volume_um3);
        }
      }
    }
  }
  std::cout << objects << " noise objects, " << flagged << " below resolution, the largest "
            << largest << " um3; the lowest auto iso " << lowest_auto << "\n";
  // The noise does cross the levels, and the smallest specks are flagged.
  EXPECT_GT(objects, 100);
  EXPECT_GT(flagged, 10);
}

// A real ball and, away from it, single hot voxels and 2 x 2 x 2 blobs.
struct SpeckField {
  Phantom with, without;
};

SpeckField speck_field(int bits, double speck_value) {
  PhantomSpec spec;
  spec.width = spec.height = 64;
  spec.depth = 40;
  spec.psf_sigma_xy_um = kPsfXy;
  spec.psf_sigma_z_um = kPsfZ;
  spec.bits = bits;
  Ellipsoid ball;
  ball.center_um = {4.5, 6.2, 5.2};
  ball.semi_axes_um = {2.5, 2.5, 2.5};
  SpeckField f{testing::render(spec, {ball}), {}};
  f.without = f.with;
  struct Speck {
    int x, y, z, size;
  };
  for (Speck sp : {Speck{52, 8, 8, 1},
                   {52, 30, 20, 1},
                   {56, 52, 31, 1},
                   {45, 18, 30, 2},
                   {46, 44, 10, 2},
                   {58, 40, 18, 2}}) {
    for (int z = sp.z; z < sp.z + sp.size; ++z) {
      for (int y = sp.y; y < sp.y + sp.size; ++y) {
        for (int x = sp.x; x < sp.x + sp.size; ++x) {
          const std::size_t i = std::size_t(y) * std::size_t(spec.width) + std::size_t(x);
          if (bits == 8) {
            f.with.slices8[std::size_t(z)][i] = std::uint8_t(speck_value);
          } else {
            f.with.slices16[std::size_t(z)][i] = std::uint16_t(speck_value);
          }
        }
      }
    }
  }
  return f;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(CorrectionLimits, SpecksBesideARealBallAreFlaggedOrSmall) {
  const double v_ball = 4 * kPi / 3 * std::pow(2.5, 3), a_ball = 4 * kPi * 2.5 * 2.5;
  int specks = 0, flagged = 0;
  double largest = 0;
  // 16 bits: hot voxels far above the plateau outlive the smoothing.
  for (auto [bits, value] : {std::pair{8, 255.0}, {16, 250.0}, {16, 4000.0}}) {
    const SpeckField f = speck_field(bits, value);
    for (const Pipeline& p : pipelines(130, f.with.blur_sigma_um)) {
      // Voxels 16 times the plateau are what an auto iso takes for the
      // objects (its Otsu classes): fixed levels only.
      if (value > 255 && !p.settings.iso) continue;
      SCOPED_TRACE(std::to_string(bits) + " bits, specks at " + std::to_string(value) + ", " +
                   p.name);
      const MeasurementResult alone = testing::measure(f.without, p.settings);
      const MeasurementResult r = testing::measure(f.with, p.settings);
      ASSERT_EQ(alone.objects.size(), 1u);
      for (const std::string& w : alone.warnings) EXPECT_THAT(w, ::testing::Not(HasSubstr("held")));
      expect_within_limits(r, p.settings);
      // The ball: the one object of 10 um3 or more, as accurate as alone.
      const ObjectMeasurement* ball = nullptr;
      for (const ObjectMeasurement& o : r.objects) {
        if (o.volume_um3 >= 10) {
          EXPECT_EQ(ball, nullptr) << o;
          ball = &o;
        } else {
          ++specks;
          flagged += o.below_resolution ? 1 : 0;
          largest = std::max(largest, o.volume_um3);
        }
      }
      ASSERT_NE(ball, nullptr);
      EXPECT_FALSE(ball->below_resolution);
      const ObjectMeasurement& b = alone.objects[0];
      if (p.settings.iso) {  // the same level: the same bits
        EXPECT_TRUE(same_bits(ball->volume_um3, b.volume_um3));
        EXPECT_TRUE(same_bits(ball->area_um2, b.area_um2));
      }
      if (p.settings.blur_sigma_um) {  // the PSF's bias corrected: within 1 % (MeasureAccuracy's)
        EXPECT_NEAR(ball->volume_um3 / v_ball, 1.0, 0.01);
        EXPECT_NEAR(ball->area_um2 / a_ball, 1.0, 0.01);
      } else {  // the prefilter's corrected only: what the ball alone reads
        EXPECT_NEAR(ball->volume_um3 / b.volume_um3, 1.0, 1e-3);
        EXPECT_NEAR(ball->area_um2 / b.area_um2, 1.0, 1e-3);
      }
    }
  }
  std::cout << specks << " specks, " << flagged << " below resolution, the largest " << largest
            << " um3\n";
  EXPECT_GE(specks, 6 * 3);  // the raw pipelines see every speck
  EXPECT_GT(flagged, 0);
}

// Real objects the blur resolves are left alone: balls and ellipsoids down
// to 1 um semi-axes under the notes' PSF, noise-free and at 20 photons,
// through the pipelines above, are neither flagged nor held.
TEST(CorrectionLimits, ObjectsOfOneMicronAndMoreAreNeitherFlaggedNorHeld) {
  std::mt19937_64 rng(1998);
  int measured = 0;
  for (const std::array<double, 3>& axes : {std::array<double, 3>{1.0, 1.0, 1.0},
                                            {1.5, 1.5, 1.5},
                                            {1.6, 1.3, 1.0},
                                            {3.0, 1.0, 1.0},
                                            {2.5, 2.5, 1.0},
                                            {2.2, 1.4, 1.1}}) {
    for (double photons : {0.0, 20.0}) {
      PhantomSpec spec;
      spec.width = spec.height = 48;
      spec.depth = 34;
      spec.psf_sigma_xy_um = kPsfXy;
      spec.psf_sigma_z_um = kPsfZ;
      spec.photons_at_plateau = photons;
      spec.excess_noise_factor = photons > 0 ? 1.2 : 1.0;
      Ellipsoid e;
      e.center_um = {4.6, 4.7, 4.4};
      e.semi_axes_um = axes;
      e.rotation = testing::random_rotation(rng);
      const Phantom ph = testing::render(spec, {e});
      for (const Pipeline& p : pipelines(130, ph.blur_sigma_um)) {
        if (!p.settings.blur_sigma_um) continue;
        SCOPED_TRACE(::testing::PrintToString(axes) + ", " + std::to_string(photons) +
                     " photons, " + p.name);
        MeasureSettings s = p.settings;
        s.min_object_um3 =
            1;  // the raw surface's noise specks aside (the objects are 4 um3 and more)
        const MeasurementResult r = testing::measure(ph, s);
        ASSERT_EQ(r.objects.size(), 1u);
        EXPECT_FALSE(r.objects[0].below_resolution);
        EXPECT_LE(r.objects[0].sphericity, 1.0);
        for (const std::string& w : r.warnings) EXPECT_THAT(w, ::testing::Not(HasSubstr("held")));
        ++measured;
      }
    }
  }
  EXPECT_EQ(measured, 6 * 2 * 3);
}

// Dead voxels inside the ball: cavities of a voxel or eight on the raw
// surface, whose corrections would otherwise be taken off its material.
TEST(CorrectionLimits, DeadVoxelsDoNotEatTheMaterialAroundThem) {
  const double v_ball = 4 * kPi / 3 * std::pow(2.5, 3);
  for (int bits : {8, 16}) {
    SCOPED_TRACE(std::to_string(bits) + " bits");
    SpeckField f = speck_field(bits, 255);
    Phantom dead = f.without;
    for (auto [x, y, z, size] : {std::array<int, 4>{21, 30, 18, 1},
                                 {25, 34, 22, 1},
                                 {23, 27, 20, 1},
                                 {19, 33, 21, 1},
                                 {27, 31, 17, 1},
                                 {22, 33, 14, 2}}) {
      for (int k = z; k < z + size; ++k) {
        for (int j = y; j < y + size; ++j) {
          for (int i = x; i < x + size; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(dead.grid.width) + std::size_t(i);
            if (bits == 8) {
              dead.slices8[std::size_t(k)][p] = 10;
            } else {
              dead.slices16[std::size_t(k)][p] = 10;
            }
          }
        }
      }
    }
    MeasureSettings s;
    s.prefilter = Prefilter::None;
    s.iso = 130;
    s.blur_sigma_um = f.without.blur_sigma_um;
    const MeasurementResult alone = testing::measure(f.without, s);
    const MeasurementResult r = testing::measure(dead, s);
    ASSERT_EQ(alone.objects.size(), 1u);
    ASSERT_EQ(r.objects.size(), 1u);
    const ObjectMeasurement& o = r.objects[0];
    EXPECT_LT(o.volume_um3, o.enclosed_volume_um3);  // the cavities are there
    EXPECT_TRUE(same_bits(o.enclosed_volume_um3, alone.objects[0].enclosed_volume_um3));
    EXPECT_TRUE(same_bits(o.area_um2, alone.objects[0].area_um2));
    // Six cavities of at most eight voxels (0.08 um3) between them.
    EXPECT_NEAR(o.volume_um3, alone.objects[0].volume_um3, 0.1);
    EXPECT_NEAR(o.volume_um3 / v_ball, 1.0, 0.01);
    EXPECT_TRUE(r.warnings.empty());  // noise holes are no news
  }
}

TEST(CorrectionLimits, BelowResolutionObjectsAreListedWithAWarning) {
  const SpeckField f = speck_field(8, 255);
  MeasureSettings s;
  s.prefilter = Prefilter::None;
  s.iso = 130;
  s.blur_sigma_um = f.with.blur_sigma_um;
  const MeasurementResult r = testing::measure(f.with, s);
  int flagged = 0;
  for (const ObjectMeasurement& o : r.objects) flagged += o.below_resolution ? 1 : 0;
  ASSERT_GT(flagged, 0);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_THAT(r.warnings,
              ::testing::Contains(HasSubstr(std::to_string(flagged) + " objects thinner")));
  // Counted, not listed, below min_object_um3: no warning for them.
  s.min_object_um3 = 10;
  const MeasurementResult listed = testing::measure(f.with, s);
  ASSERT_EQ(listed.objects.size(), 1u);
  EXPECT_EQ(listed.small_objects, int(r.objects.size()) - 1);
  EXPECT_TRUE(listed.warnings.empty());
  // Without the blur known there is no PSF to compare with: nothing flagged.
  s.blur_sigma_um.reset();
  s.min_object_um3 = 0;
  for (const ObjectMeasurement& o : testing::measure(f.with, s).objects)
    EXPECT_FALSE(o.below_resolution);
}

}  // namespace
}  // namespace pinhole::processing
