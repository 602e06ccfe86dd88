// Accuracy of the default pipeline (auto iso, gaussian-3d, the PSF given) on
// objects whose interiors clip at 255 (label accuracy;slow): balls and
// ellipsoids of 3-8 um semi-axes at random orientations and sub-voxel
// centres, the report's voxels and PSF, photon noise through a PMT, true
// contrasts from just above the 8-bit range to 2.5 times it (half to all of
// the interior clipped). Errors against the analytic solid
// (docs/measurement.md, "Clipped objects").
//
// Regenerate the figures of docs/measurement.md with
//   build/tests/unit/processing/accuracy/processing_clipped_accuracy_sweep_test

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "support/measure_phantom.hpp"
#include "support/sweep_budget.hpp"
#include "support/sweep_case.hpp"

namespace pinhole::processing {
namespace {

struct ClippedCase {
  testing::Ellipsoid ellipsoid;
  testing::PhantomSpec spec;
};

// Case i: semi-axes from 3 to 8 um (every third a ball), contrast 250 to 640
// over a background of 10, 20 to 60 photons in the (unclipped) plateau.
ClippedCase clipped_case(int i) {
  std::mt19937_64 rng(4242 + std::uint64_t(i));
  std::uniform_real_distribution<double> u(0, 1);
  testing::Ellipsoid e;
  const double shortest = 3 + 3 * u(rng);
  if (i % 3 == 0) {
    e.semi_axes_um = {shortest, shortest, shortest};
  } else {
    e.semi_axes_um = {shortest * (1 + 0.35 * u(rng)),
                      std::min(8.0, shortest * (1.2 + 0.3 * u(rng))), shortest};
  }
  e.rotation = testing::random_rotation(rng);
  testing::PhantomSpec spec;
  spec.psf_sigma_xy_um = testing::kSweepPsfXy;
  spec.psf_sigma_z_um = testing::kSweepPsfZ;
  spec.supersampling = 3;
  spec.background = 10;
  spec.plateau = 10 + 250 + 390 * double(i % 4) / 3 + 20 * u(rng);
  spec.photons_at_plateau = 20 + 40 * u(rng);
  spec.excess_noise_factor = 1.2;
  spec.noise_seed = 77 + std::uint64_t(i);
  double extent[3];
  for (int a = 0; a < 3; ++a) {
    double s2 = 0;
    for (int j = 0; j < 3; ++j) s2 += std::pow(e.rotation[a][j] * e.semi_axes_um[j], 2);
    extent[a] = std::sqrt(s2) + 1.2;
  }
  spec.width = int(std::ceil(2 * extent[0] / spec.pixel_x_um)) + 2;
  spec.height = int(std::ceil(2 * extent[1] / spec.pixel_y_um)) + 2;
  spec.depth = int(std::ceil(2 * extent[2] / spec.step_z_um)) + 2;
  e.center_um = {extent[0] + u(rng) * spec.pixel_x_um, extent[1] + u(rng) * spec.pixel_y_um,
                 extent[2] + u(rng) * spec.step_z_um};
  return {e, spec};
}

// The share of the interior (blurred coverage >= 0.999) at the top of the range.
double clipped_share(const testing::Phantom& ph) {
  std::size_t interior = 0, clipped = 0;
  const std::size_t plane = std::size_t(ph.grid.width) * ph.grid.height;
  for (int k = 0; k < ph.grid.depth; ++k) {
    for (std::size_t p = 0; p < plane; ++p) {
      if (ph.coverage[std::size_t(k) * plane + p] < 0.999) continue;
      ++interior;
      clipped += ph.slices8[std::size_t(k)][p] == 255 ? 1 : 0;
    }
  }
  return interior ? double(clipped) / double(interior) : 0.0;
}

TEST(ClippedAccuracySweep, DefaultPipelineReadsTheRimsOfClippedObjects) {
  const int cases = testing::sweep_cases(12, 2);
  double worst_v = 0, worst_a = 0, least_clip = 1, most_clip = 0;
  std::printf(
      "| case | semi-axes (um) | contrast | read | clipped | volume | area "
      "|\n|---|---|---|---|---|---|---|\n");
  for (int i = 0; i < cases; ++i) {
    const ClippedCase c = clipped_case(i);
    const testing::Phantom ph = testing::render(c.spec, {c.ellipsoid});
    MeasureSettings s;  // the defaults: auto iso, gaussian-3d
    s.min_object_um3 = 1;
    s.blur_sigma_um = ph.blur_sigma_um;
    const MeasurementResult r = testing::measure(ph, s);
    ASSERT_FALSE(r.objects.empty()) << "case " << i;
    const ObjectMeasurement* o = &r.objects.front();
    for (const ObjectMeasurement& m : r.objects) {
      if (m.volume_um3 > o->volume_um3) o = &m;
    }
    const bool noted = std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
      return w.find("objects clip: level read from the rim") != std::string::npos;
    });
    EXPECT_TRUE(noted) << "case " << i;
    const auto& a = c.ellipsoid.semi_axes_um;
    const double dv = 100 * (o->volume_um3 / testing::ellipsoid_volume(a) - 1);
    const double da = 100 * (o->area_um2 / testing::ellipsoid_area(a) - 1);
    const double clip = clipped_share(ph);
    least_clip = std::min(least_clip, clip);
    most_clip = std::max(most_clip, clip);
    worst_v = std::max(worst_v, std::abs(dv));
    worst_a = std::max(worst_a, std::abs(da));
    std::printf("| %d | %.2f x %.2f x %.2f | %.0f | %.0f | %.1f %% | %+.3f %% | %+.3f %% |\n", i,
                a[0], a[1], a[2], c.spec.plateau - c.spec.background, r.contrast_interior,
                100 * clip, dv, da);
  }
  std::printf(
      "clipped sweep: %d cases, %.1f-%.1f %% of the interior clipped: worst volume %.3f %%, "
      "worst area %.3f %%\n",
      cases, 100 * least_clip, 100 * most_clip, worst_v, worst_a);
  if (!testing::check_sweep_bounds()) return;
  EXPECT_LT(worst_v, 0.5);
  EXPECT_LT(worst_a, 1.0);
}

}  // namespace
}  // namespace pinhole::processing
