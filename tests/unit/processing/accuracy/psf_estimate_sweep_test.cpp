// The PSF estimate against the phantoms' truth over a sweep (label
// accuracy;slow): 24 fields of two ellipsoids each (shortest semi-axis 2-3 um
// and 4-7 um, up to 1.3:1, random orientations), six PSFs (lateral FWHM
// 0.20-0.35 um, axial 0.50-0.90 um), two voxel grids (the report's 0.1946 x
// 0.1946 x 0.2622 um and 0.1 x 0.1 x 0.3 um), 8 and 16 bit, noise-free and
// photon-limited (20-50 and 5-10 photons in the interior, PMT excess noise
// 1.2). Truth: the blur the phantom applied (its kernel's and the partial
// volume's variance, Phantom::blur_sigma_um). Then each field measured by the
// default pipeline (auto iso, gaussian-3d) with blur_sigma_um = the truth,
// the estimate, and none, against the analytic volumes and areas.
//
// Regenerate the tables of docs/measurement.md ("PSF from the data") with
//   build/tests/unit/processing/accuracy/processing_psf_estimate_sweep_test | grep '^|'

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "pinhole/processing/psf_estimate.hpp"
#include "support/measure_phantom.hpp"
#include "support/phantom.hpp"
#include "support/sweep_budget.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::PhantomSpec;

constexpr double kFwhm = 2.3548200450309493;  // 2 sqrt(2 ln 2)
// (lateral, axial) FWHM, um.
constexpr std::array<std::array<double, 2>, 6> kPsfs{
    {{0.20, 0.50}, {0.25, 0.70}, {0.30, 0.80}, {0.35, 0.90}, {0.20, 0.90}, {0.35, 0.50}}};
constexpr const char* kClassNames[3] = {"noise-free", "20-50 photons", "5-10 photons"};

struct Case {
  int index = 0, noise_class = 0, grid = 0;
  double fwhm_xy = 0, fwhm_z = 0, photons = 0;
  int bits = 8;
  PhantomSpec spec;
  std::vector<Ellipsoid> truth;
};

// Case i: class i / 8; within it the grid alternates and the PSFs cycle.
Case make_case(int i, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Case c;
  c.index = i;
  c.noise_class = i / 8;
  const int j = i % 8;
  c.grid = j % 2;
  const auto& psf = kPsfs[std::size_t((j + 3 * c.noise_class) % 6)];
  c.fwhm_xy = psf[0];
  c.fwhm_z = psf[1];
  PhantomSpec& spec = c.spec;
  if (c.grid == 1) {
    spec.pixel_x_um = spec.pixel_y_um = 0.1;
    spec.step_z_um = 0.3;
  }
  spec.psf_sigma_xy_um = c.fwhm_xy / kFwhm;
  spec.psf_sigma_z_um = c.fwhm_z / kFwhm;
  spec.supersampling = 3;
  c.bits = (j / 2) % 2 == 0 ? 8 : 16;
  spec.bits = c.bits;
  if (c.noise_class == 0) {
    spec.background = c.bits == 8 ? 10 : 400;
    spec.plateau = c.bits == 8 ? 250 : 30000;
  } else {
    // A gain that leaves the plateau's shot noise unclipped.
    spec.background = c.bits == 8 ? 4 : 80;
    spec.plateau = c.bits == 8 ? 100 : 2000;
    c.photons = c.noise_class == 1 ? 20 + 30 * j / 7.0 : 5 + 5 * j / 7.0;
    spec.photons_at_plateau = c.photons;
    spec.excess_noise_factor = 1.2;
    spec.noise_seed = std::uint64_t(100 + i);
  }
  // Two objects side by side along x, each in a cell with the blur's margin.
  const double margin = 1.5 + 4 * spec.psf_sigma_z_um;
  double x0 = 0, height = 0, depth = 0;
  for (int k = 0; k < 2; ++k) {
    Ellipsoid e;
    const double shortest = k == 0 ? 2 + u(rng) : 4 + 3 * u(rng);
    e.semi_axes_um = {shortest * (1 + 0.3 * u(rng)), shortest * (1 + 0.3 * u(rng)), shortest};
    e.rotation = testing::random_rotation(rng);
    std::array<double, 3> extent{};
    for (std::size_t a = 0; a < 3; ++a) {
      double s2 = 0;
      for (std::size_t b = 0; b < 3; ++b) s2 += std::pow(e.rotation[a][b] * e.semi_axes_um[b], 2);
      extent[a] = std::sqrt(s2) + margin;
    }
    // y and z: jitter now, the field's middle added below.
    e.center_um = {x0 + extent[0] + u(rng) * spec.pixel_x_um, u(rng) * spec.pixel_y_um,
                   u(rng) * spec.step_z_um};
    x0 += 2 * extent[0];
    height = std::max(height, 2 * extent[1]);
    depth = std::max(depth, 2 * extent[2]);
    c.truth.push_back(e);
  }
  for (Ellipsoid& e : c.truth) {
    e.center_um[1] += 0.5 * height;
    e.center_um[2] += 0.5 * depth;
  }
  spec.width = int(std::ceil(x0 / spec.pixel_x_um)) + 1;
  spec.height = int(std::ceil(height / spec.pixel_y_um)) + 1;
  spec.depth = int(std::ceil(depth / spec.step_z_um)) + 1;
  return c;
}

struct Errors {
  int n = 0;
  double worst = 0, sum = 0;
  void add(double x) {
    ++n;
    worst = std::max(worst, std::abs(x));
    sum += x;
  }
  double mean() const { return n ? sum / n : 0; }
};

struct ClassStats {
  Errors sx, sz;
  int within_2se = 0, estimated = 0;
  // [source][0 volume, 1 area]: blur = truth, estimate, none.
  Errors shape[3][2];
};

// The field measured by the default pipeline, each truth matched to the
// nearest object's centroid: volume and area errors (%), per truth.
std::vector<std::array<double, 2>> measure_errors(
    const testing::Phantom& ph, const std::vector<Ellipsoid>& truth,
    const std::optional<std::array<double, 3>>& blur) {
  MeasureSettings s;
  s.blur_sigma_um = blur;
  s.min_object_um3 = 1.0;
  const MeasurementResult r = testing::measure(ph, s);
  std::vector<std::array<double, 2>> out;
  for (const Ellipsoid& e : truth) {
    const ObjectMeasurement* nearest = nullptr;
    double best = 1e300;
    for (const ObjectMeasurement& o : r.objects) {
      double d2 = 0;
      for (std::size_t k = 0; k < 3; ++k) d2 += std::pow(o.centroid_um[k] - e.center_um[k], 2);
      if (d2 < best) best = d2, nearest = &o;
    }
    EXPECT_NE(nearest, nullptr);
    if (!nearest) continue;
    EXPECT_LT(std::sqrt(best), 0.2) << "no object at a truth's centre";
    out.push_back({100 * (nearest->volume_um3 / testing::ellipsoid_volume(e.semi_axes_um) - 1),
                   100 * (nearest->area_um2 / testing::ellipsoid_area(e.semi_axes_um) - 1)});
  }
  return out;
}

TEST(PsfEstimateSweep, AgainstThePhantomsBlur) {
  std::mt19937_64 rng(2026);
  ClassStats stats[3];
  std::printf(
      "| case | grid | FWHM xy / z um | photons | bits | shortest semi-axes um | sigma_xy true / "
      "estimated um "
      "| sigma_z true / estimated um |\n|---|---|---|---|---|---|---|---|\n");
  // Quick: the first case of each noise class.
  for (int i = 0; i < 24; i += testing::quick_sweep() ? 8 : 1) {
    const Case c = make_case(i, rng);
    const testing::Phantom ph = testing::render(c.spec, c.truth);
    std::vector<SliceView> views;
    for (int k = 0; k < ph.grid.depth; ++k) views.push_back(testing::view_of(ph, k));
    const PsfEstimate e = estimate_psf(ph.grid, views, ph.z_um);
    ClassStats& st = stats[c.noise_class];
    EXPECT_TRUE(e.estimable) << "case " << i << ": " << e.reason;
    const double tx = ph.blur_sigma_um[0], tz = ph.blur_sigma_um[2];
    std::printf(
        "| %d | %s | %.2f / %.2f | %s | %d | %.2f, %.2f | %.4f / %.4f +- %.4f | %.4f / %.4f +- "
        "%.4f |\n",
        i, c.grid == 0 ? "0.1946 x 0.2622" : "0.1 x 0.3", c.fwhm_xy, c.fwhm_z,
        c.photons > 0 ? std::to_string(int(std::lround(c.photons))).c_str() : "-", c.bits,
        c.truth[0].semi_axes_um[2], c.truth[1].semi_axes_um[2], tx, e.sigma_xy_um, e.sigma_xy_se_um,
        tz, e.sigma_z_um, e.sigma_z_se_um);
    std::fflush(stdout);
    if (!e.estimable) continue;
    ++st.estimated;
    st.sx.add(100 * (e.sigma_xy_um / tx - 1));
    st.sz.add(100 * (e.sigma_z_um / tz - 1));
    st.within_2se += std::abs(e.sigma_xy_um - tx) < 2 * e.sigma_xy_se_um;
    st.within_2se += std::abs(e.sigma_z_um - tz) < 2 * e.sigma_z_se_um;
    const std::optional<std::array<double, 3>> blurs[3] = {ph.blur_sigma_um, e.blur_sigma_um(),
                                                           std::nullopt};
    for (int source = 0; source < 3; ++source) {
      for (const auto& [dv, da] : measure_errors(ph, c.truth, blurs[source])) {
        st.shape[source][0].add(dv);
        st.shape[source][1].add(da);
      }
    }
  }
  std::printf(
      "\n| data | cases | worst sigma_xy err %% | mean sigma_xy err %% | worst sigma_z err %% | "
      "mean sigma_z err %% "
      "| within 2 SE |\n|---|---|---|---|---|---|---|\n");
  for (int k = 0; k < 3; ++k) {
    const ClassStats& st = stats[k];
    std::printf("| %s | %d | %.1f | %+.1f | %.1f | %+.1f | %d of %d |\n", kClassNames[k],
                st.estimated, st.sx.worst, st.sx.mean(), st.sz.worst, st.sz.mean(), st.within_2se,
                2 * st.estimated);
  }
  const char* sources[3] = {"the phantom's blur", "estimated", "none"};
  std::printf(
      "\n| data | blur_sigma_um | objects | worst volume err %% | mean volume err %% | worst area "
      "err %% "
      "| mean area err %% |\n|---|---|---|---|---|---|---|\n");
  for (int k = 0; k < 3; ++k) {
    for (int source = 0; source < 3; ++source) {
      const Errors& v = stats[k].shape[source][0];
      const Errors& a = stats[k].shape[source][1];
      std::printf("| %s | %s | %d | %.2f | %+.2f | %.2f | %+.2f |\n", kClassNames[k],
                  sources[source], v.n, v.worst, v.mean(), a.worst, a.mean());
    }
  }
  std::fflush(stdout);
  if (!testing::check_sweep_bounds()) return;
  for (const ClassStats& st : stats) EXPECT_EQ(st.estimated, 8);
  // Noise-free: sigma_z to 5 %, sigma_xy to 7 %: the two lateral FWHM 0.20 um
  // cases on the 0.1946 um grid read 6.5 % narrow, the phantom's sampled
  // kernel at 0.44 pixel being a staircase (a continuous Gaussian there reads
  // within 2 %: psf_estimate_test.cpp, ContinuousBlurAtTheSamplingLimit).
  EXPECT_LE(stats[0].sz.worst, 5.0);
  EXPECT_LE(stats[0].sx.worst, 7.0);
  EXPECT_LE(stats[1].sx.worst, 5.0);
  EXPECT_LE(stats[1].sz.worst, 5.0);
  EXPECT_LE(stats[2].sx.worst, 10.0);
  EXPECT_LE(stats[2].sz.worst, 10.0);
  // In noise the standard errors cover the truth as they should (2 SE: 95 %).
  EXPECT_GE(stats[1].within_2se, 13);
  EXPECT_GE(stats[2].within_2se, 13);
  // Measured with the estimate, the volumes and areas are as good as with the
  // phantom's own blur (where the noise does not swamp both), and much better
  // than without a blur.
  for (int k = 0; k < 2; ++k) {
    for (int q = 0; q < 2; ++q) {
      EXPECT_LE(stats[k].shape[1][q].worst, stats[k].shape[0][q].worst + 0.15) << kClassNames[k];
      EXPECT_LE(stats[k].shape[1][q].worst + 1.0, stats[k].shape[2][q].worst) << kClassNames[k];
    }
  }
}

}  // namespace
}  // namespace pinhole::processing
