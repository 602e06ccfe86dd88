// Accuracy of the default pipeline (auto iso, gaussian-3d, blur correction)
// beyond single ellipsoids (label accuracy;slow): tori, two overlapping balls,
// balls of 1-2 um, the report's bead and small ellipsoids, alone and in fields,
// noise-free and at 5-10 photons per plateau voxel, with the PSF given and
// with the PSF estimated from the data (estimate_psf). One table row per
// family, pipeline and PSF source: worst and mean errors against the analytic
// solid, and the targets the measurer is working towards.
//
// Regenerate the table of docs/measurement.md ("Beyond ellipsoids") with
//   build/tests/unit/processing/accuracy/processing_accuracy_families_sweep_test | grep '^|'

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pinhole/processing/psf_estimate.hpp"
#include "support/family_cases.hpp"
#include "support/measure_phantom.hpp"
#include "support/sweep_budget.hpp"

namespace pinhole::processing {
namespace {

using testing::Family;

enum class Psf { Given, Estimated };

struct Row {
  Family family;
  double photons_lo = 0, photons_hi = 0;  // 0: noise-free
  Psf psf;
  int cases = 16;
  // Checked (regressions), in %: the worst case may not exceed these.
  double volume_bound, area_bound;
  // What the measurer aims at, printed as met / NOT MET.
  double volume_target, area_target;
};

struct Stats {
  int objects = 0, missed = 0, unestimable = 0;
  double worst_v = 0, worst_a = 0, sum_v = 0, sum_a = 0;
  void add(double dv, double da) {
    ++objects;
    worst_v = std::max(worst_v, std::abs(dv));
    worst_a = std::max(worst_a, std::abs(da));
    sum_v += dv;
    sum_a += da;
  }
};

// The listed object whose centroid lies in the truth's cell and nearest its
// centre; null when none does.
const ObjectMeasurement* match(const MeasurementResult& r, const testing::TruthObject& t) {
  const ObjectMeasurement* best = nullptr;
  double best_d = 1e300;
  for (const ObjectMeasurement& o : r.objects) {
    if (o.centroid_um[0] < t.cell_x0_um || o.centroid_um[0] >= t.cell_x1_um) continue;
    const double d = std::hypot(o.centroid_um[0] - t.center_um[0], o.centroid_um[1] - t.center_um[1],
                                o.centroid_um[2] - t.center_um[2]);
    if (d < best_d) best_d = d, best = &o;
  }
  return best;
}

Stats run_row(const Row& row) {
  Stats st;
  for (int i = 0; i < testing::sweep_cases(row.cases); ++i) {
    const testing::FamilyCase c = testing::family_case(row.family, i, row.photons_lo, row.photons_hi);
    testing::BodyField field;
    for (const auto& b : c.bodies) field.parts.push_back(b.get());
    const testing::Phantom ph = testing::render(c.spec, field);
    MeasureSettings s;  // the defaults: auto iso, gaussian-3d
    s.min_object_um3 = 1;
    if (row.psf == Psf::Given) {
      s.blur_sigma_um = ph.blur_sigma_um;
    } else {
      std::vector<SliceView> views;
      for (int k = 0; k < ph.grid.depth; ++k) views.push_back(testing::view_of(ph, k));
      const PsfEstimate e = estimate_psf(ph.grid, views, ph.z_um);
      // As pinhole measure does: no blur correction where the data cannot tell the blur.
      if (e.estimable) s.blur_sigma_um = e.blur_sigma_um();
      else ++st.unestimable;
    }
    const MeasurementResult r = testing::measure(ph, s);
    for (const testing::TruthObject& t : c.truth) {
      const ObjectMeasurement* o = match(r, t);
      if (!o) {
        ++st.missed;
        ADD_FAILURE() << family_name(row.family) << " case " << i << ": no object at a truth";
        continue;
      }
      const double dv = 100 * (o->volume_um3 / t.volume_um3 - 1);
      const double da = 100 * (o->area_um2 / t.area_um2 - 1);
      if (std::getenv("PINHOLE_SWEEP_CASES")) {
        std::printf("case %d dz %.4f photons %.1f V %.2f: dV %+.3f %% dA %+.3f %% iso %.1f (channel %.1f, "
                    "contrast interior %.1f steps %.1f)%s\n", i, c.spec.step_z_um, c.spec.photons_at_plateau,
                    t.volume_um3, dv, da, o->iso, r.iso, r.contrast_interior, r.contrast_steps,
                    o->below_resolution ? " below resolution" : "");
      }
      st.add(dv, da);
    }
  }
  return st;
}

std::string photons_of(const Row& row) {
  if (row.photons_hi <= 0) return "noise-free";
  return std::to_string(int(row.photons_lo)) + "-" + std::to_string(int(row.photons_hi)) + " photons";
}

class FamiliesSweep : public ::testing::TestWithParam<Row> {};

TEST_P(FamiliesSweep, WorstCaseWithinBounds) {
  const Row row = GetParam();
  const Stats st = run_row(row);
  ASSERT_GT(st.objects, 0);
  const bool met = st.worst_v <= row.volume_target && st.worst_a <= row.area_target;
  std::printf("| family | data | PSF | objects | worst volume err %% | mean volume err %% | "
              "worst area err %% | mean area err %% | target V / A %% |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  const std::string psf = row.psf == Psf::Given ? "given"
                          : st.unestimable == 0
                              ? "estimated"
                              : "estimated (" + std::to_string(st.unestimable) + " not estimable: none)";
  std::printf("| %s | %s | %s | %d | %.2f | %+.2f | %.2f | %+.2f | %.2f / %.2f %s |\n",
              family_name(row.family), photons_of(row).c_str(), psf.c_str(), st.objects, st.worst_v,
              st.sum_v / st.objects, st.worst_a, st.sum_a / st.objects, row.volume_target,
              row.area_target, met ? "met" : "NOT MET");
  std::fflush(stdout);
  if (!testing::check_sweep_bounds()) return;
  EXPECT_GE(st.objects, 16);
  EXPECT_LE(st.worst_v, row.volume_bound);
  EXPECT_LE(st.worst_a, row.area_bound);
}

// Targets: PSF given 0.3 / 0.6 % noise-free, 0.5 / 1.0 % photon-limited;
// estimated 0.5 / 0.75 % noise-free, 0.75 / 1.0 % photon-limited.
constexpr double kFree = 0, kLo = 5, kHi = 10;
// The bounds hold today's worst cases with a margin (regressions fail); the
// targets are where the measurer is going (docs/measurement.md, "Beyond
// ellipsoids": what misses them and why).
INSTANTIATE_TEST_SUITE_P(
    NoiseFree, FamiliesSweep,
    ::testing::Values(Row{Family::Tori, kFree, kFree, Psf::Given, 16, 0.35, 0.7, 0.3, 0.6},
                      Row{Family::BallPairs, kFree, kFree, Psf::Given, 16, 0.2, 1.8, 0.3, 0.6},
                      Row{Family::SmallBalls, kFree, kFree, Psf::Given, 16, 0.6, 0.5, 0.3, 0.6},
                      Row{Family::Ellipsoids, kFree, kFree, Psf::Given, 16, 0.25, 0.15, 0.3, 0.6},
                      Row{Family::Fields, kFree, kFree, Psf::Given, 6, 0.35, 1.65, 0.3, 0.6},
                      Row{Family::Tori, kFree, kFree, Psf::Estimated, 16, 0.65, 0.5, 0.5, 0.75},
                      Row{Family::BallPairs, kFree, kFree, Psf::Estimated, 16, 0.45, 1.9, 0.5, 0.75},
                      // 12 of the 16 single small balls show too few boundaries to
                      // estimate from: measured without blur correction, as pinhole measure does.
                      Row{Family::SmallBalls, kFree, kFree, Psf::Estimated, 16, 7.5, 5.5, 0.5, 0.75},
                      Row{Family::Ellipsoids, kFree, kFree, Psf::Estimated, 16, 0.4, 0.2, 0.5, 0.75},
                      Row{Family::Fields, kFree, kFree, Psf::Estimated, 6, 0.75, 1.75, 0.5, 0.75}));
INSTANTIATE_TEST_SUITE_P(
    PhotonLimited, FamiliesSweep,
    ::testing::Values(Row{Family::Tori, kLo, kHi, Psf::Given, 16, 1.1, 1.85, 0.5, 1.0},
                      Row{Family::BallPairs, kLo, kHi, Psf::Given, 16, 1.15, 1.05, 0.5, 1.0},
                      Row{Family::Bead, kLo, kHi, Psf::Given, 16, 0.2, 1.5, 0.5, 1.0},
                      Row{Family::Ellipsoids, kLo, kHi, Psf::Given, 16, 1.7, 1.6, 0.5, 1.0},
                      Row{Family::Fields, kLo, kHi, Psf::Given, 6, 0.7, 1.5, 0.5, 1.0},
                      Row{Family::Tori, kLo, kHi, Psf::Estimated, 16, 1.4, 1.85, 0.75, 1.0},
                      Row{Family::BallPairs, kLo, kHi, Psf::Estimated, 16, 1.55, 1.25, 0.75, 1.0},
                      Row{Family::Bead, kLo, kHi, Psf::Estimated, 16, 0.35, 1.5, 0.75, 1.0},
                      Row{Family::Ellipsoids, kLo, kHi, Psf::Estimated, 16, 2.0, 1.7, 0.75, 1.0},
                      Row{Family::Fields, kLo, kHi, Psf::Estimated, 6, 0.6, 1.45, 0.75, 1.0}));

}  // namespace
}  // namespace pinhole::processing
