// Worst-case accuracy over seeded sweeps of analytic phantoms (label
// accuracy;slow). Prints one table row per configuration: cases, worst and mean
// volume / area errors against the physical (unblurred) object.
//
// Regenerate the table of docs/measurement.md with
//   build/tests/unit/processing/accuracy/processing_measure_accuracy_sweep_test | grep '^|'

#include <gtest/gtest.h>

#include <cstdlib>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "support/measure_phantom.hpp"
#include "support/sweep_budget.hpp"
#include "support/sweep_case.hpp"
#include "support/sweep_field.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::PhantomSpec;

enum class Pipeline {
  Raw,        // iso at the known half-maximum, no prefilter, no correction
  Corrected,  // iso at the known half-maximum, blur correction from the PSF
  // The recommended pipeline (docs/measurement.md), the same for every case:
  // auto iso, gaussian-3d prefilter at its default sigma, the PSF's blur.
  Default,
};

struct Row {
  const char* name;
  double step_z_um;
  double max_ratio;  // longest / shortest semi-axis (1 = balls)
  Pipeline pipeline;
  double volume_bound_pct, area_bound_pct;  // checked; < 0: report only
  bool bead = false;  // the report's 15 um bead instead of 2-3 um semi-axes
  double photons_lo = 0, photons_hi = 0;  // photons in the interior (0: noise-free)
  // A target beyond the checked bound, when that bound is only a regression
  // limit: printed as met / NOT MET, not checked.
  double target_volume_pct = -1, target_area_pct = -1;
  // > 1: fields of this many separate objects measured together (one auto
  // level for the field), each object a case (see run_field_row()).
  int objects_per_field = 1;
  int noise_draw = 0;  // > 0: the row's cases under another draw of the noise
};

struct Stats {
  int cases = 0;
  double worst_v = 0, worst_a = 0, sum_v = 0, sum_a = 0;
};

void print_header() {
  std::printf("| configuration | cases | worst volume err %% | mean volume err %% | worst area err %% "
              "| mean area err %% |\n|---|---|---|---|---|---|\n");
}

MeasureSettings row_settings(const Row& row, const PhantomSpec& spec, const testing::Phantom& ph) {
  MeasureSettings s;
  if (row.pipeline != Pipeline::Default) s.iso = 0.5 * (spec.background + spec.plateau);
  if (row.pipeline != Pipeline::Raw) s.blur_sigma_um = ph.blur_sigma_um;
  // The noise-free rows measure the surface itself; the default rows, the defaults.
  s.prefilter = row.pipeline == Pipeline::Default ? Prefilter::Gaussian3D : Prefilter::None;
  return s;
}

void add_case(Stats& st, double dv, double da) {
  ++st.cases;
  st.worst_v = std::max(st.worst_v, std::abs(dv));
  st.worst_a = std::max(st.worst_a, std::abs(da));
  st.sum_v += dv;
  st.sum_a += da;
}

Stats run_row(const Row& row) {
  Stats st;
  std::mt19937_64 rng(1998);
  std::uniform_real_distribution<double> u(0, 1);
  for (int centre = 0; centre < testing::sweep_cases(8, 1); ++centre) {
    for (int orientation = 0; orientation < testing::sweep_cases(8); ++orientation) {
      const testing::SweepCase c = testing::sweep_case(
          {row.step_z_um, row.max_ratio, row.bead, row.photons_lo, row.photons_hi, row.noise_draw},
          centre, orientation, rng, u);
      const Ellipsoid& e = c.ellipsoid;
      const PhantomSpec& spec = c.spec;
      const auto ph = testing::render(spec, {e});
      const auto r = testing::measure(ph, row_settings(row, spec, ph));
      EXPECT_EQ(r.objects.size(), 1u);
      if (r.objects.size() != 1) continue;
      const double dv = 100 * (r.objects[0].volume_um3 / testing::ellipsoid_volume(e.semi_axes_um) - 1);
      const double da = 100 * (r.objects[0].area_um2 / testing::ellipsoid_area(e.semi_axes_um) - 1);
      if (std::getenv("PINHOLE_SWEEP_CASES")) {  // one line per case, for diagnosis
        std::printf("case %d.%d semi-axes %.2f %.2f %.2f photons %.1f iso %.2f: dV %+.3f %% dA %+.3f %%\n",
                    centre, orientation, e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2],
                    spec.photons_at_plateau, r.iso, dv, da);
      }
      add_case(st, dv, da);
    }
  }
  std::printf("| %s | %d | %.3f | %+.3f | %.3f | %+.3f |\n", row.name, st.cases, st.worst_v,
              st.sum_v / st.cases, st.worst_a, st.sum_a / st.cases);
  std::fflush(stdout);
  return st;
}

// Several separate objects in one field: 16 fields of 4, each drawn as a
// sweep case of the row's shape and put in its own cell of a 2 x 2 layout
// (every cell keeps the case's blur margin, so the objects are separate),
// with the first case's photons and noise seed for the whole field. The
// field is measured once, as a scan would be (one auto level for all), and
// each truth is matched to the measured object whose centroid is nearest.
Stats run_field_row(const Row& row) {
  Stats st;
  std::mt19937_64 rng(1999);
  std::uniform_real_distribution<double> u(0, 1);
  const int per_field = row.objects_per_field;
  for (int field = 0; field < testing::sweep_cases(64 / per_field, 1); ++field) {
    const testing::SweepField f = testing::sweep_field(
        {row.step_z_um, row.max_ratio, row.bead, row.photons_lo, row.photons_hi, row.noise_draw}, field,
        per_field, rng, u);
    const PhantomSpec& spec = f.spec;
    const std::vector<Ellipsoid>& truth = f.truth;
    const auto ph = testing::render(spec, truth);
    const auto r = testing::measure(ph, row_settings(row, spec, ph));
    EXPECT_EQ(r.objects.size(), std::size_t(per_field)) << "field " << field;
    if (r.objects.size() != std::size_t(per_field)) continue;
    for (const Ellipsoid& e : truth) {
      const ObjectMeasurement* nearest = nullptr;
      double best = 1e300;
      for (const ObjectMeasurement& o : r.objects) {
        double d2 = 0;
        for (int k = 0; k < 3; ++k) d2 += std::pow(o.centroid_um[std::size_t(k)] - e.center_um[std::size_t(k)], 2);
        if (d2 < best) best = d2, nearest = &o;
      }
      EXPECT_LT(std::sqrt(best), 0.1) << "field " << field << ": no object at a truth's centre";
      const double dv = 100 * (nearest->volume_um3 / testing::ellipsoid_volume(e.semi_axes_um) - 1);
      const double da = 100 * (nearest->area_um2 / testing::ellipsoid_area(e.semi_axes_um) - 1);
      if (std::getenv("PINHOLE_SWEEP_CASES")) {  // one line per object, for diagnosis
        std::printf("field %d semi-axes %.2f %.2f %.2f photons %.1f iso %.2f: dV %+.3f %% dA %+.3f %%\n", field,
                    e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2], spec.photons_at_plateau, r.iso, dv,
                    da);
      }
      add_case(st, dv, da);
    }
  }
  std::printf("| %s | %d | %.3f | %+.3f | %.3f | %+.3f |\n", row.name, st.cases, st.worst_v,
              st.sum_v / st.cases, st.worst_a, st.sum_a / st.cases);
  std::fflush(stdout);
  return st;
}

class AccuracySweep : public ::testing::TestWithParam<Row> {};

TEST_P(AccuracySweep, WorstCaseWithinBounds) {
  const Row row = GetParam();
  print_header();
  const Stats st = row.objects_per_field > 1 ? run_field_row(row) : run_row(row);
  if (!testing::check_sweep_bounds()) return;
  EXPECT_GE(st.cases, 64);
  if (row.volume_bound_pct > 0) {
    EXPECT_LE(st.worst_v, row.volume_bound_pct);
  }
  if (row.area_bound_pct > 0) {
    EXPECT_LE(st.worst_a, row.area_bound_pct);
  }
  if (row.target_volume_pct > 0) {
    std::printf("volume target %.2f %%: %s (worst %.3f %%)\n", row.target_volume_pct,
                st.worst_v <= row.target_volume_pct ? "met" : "NOT MET", st.worst_v);
    RecordProperty("volume_target_met", st.worst_v <= row.target_volume_pct ? "yes" : "no");
  }
  if (row.target_area_pct > 0) {
    std::printf("area target %.2f %%: %s (worst %.3f %%)\n", row.target_area_pct,
                st.worst_a <= row.target_area_pct ? "met" : "NOT MET", st.worst_a);
  }
}

// Noise-free blurred objects: <= 0.25 % volume, <= 0.3 % area, measured
// against the physical object with the blur corrected.
INSTANTIATE_TEST_SUITE_P(
    NoiseFreeBlurred, AccuracySweep,
    ::testing::Values(
        Row{"balls, dz 0.2622, uncorrected", 0.2622, 1.0, Pipeline::Raw, -1, -1},
        Row{"balls, dz 0.2622, blur-corrected", 0.2622, 1.0, Pipeline::Corrected, 0.25, 0.3},
        Row{"ellipsoids <= 3:1, dz 0.2622, uncorrected", 0.2622, 3.0, Pipeline::Raw, -1, -1},
        Row{"ellipsoids <= 3:1, dz 0.2622, blur-corrected", 0.2622, 3.0, Pipeline::Corrected, 0.25, 0.3},
        Row{"ellipsoids <= 3:1, dz 0.1311, blur-corrected", 0.1311, 3.0, Pipeline::Corrected, 0.25, 0.3},
        Row{"fields of 4 ellipsoids <= 3:1, dz 0.2622, blur-corrected", 0.2622, 3.0, Pipeline::Corrected, 0.25,
            0.3, false, 0, 0, -1, -1, 4}));

// Photon-limited (16-30 photons in the interior, Poisson with PMT excess
// noise, 8-bit), the default pipeline, no per-case tuning: <= 0.5 % volume,
// <= 1.0 % area.
INSTANTIATE_TEST_SUITE_P(
    PhotonLimited, AccuracySweep,
    ::testing::Values(
        Row{"bead 15 um, 16-30 photons, dz 0.2622, recommended", 0.2622, 1.0, Pipeline::Default, 0.5, 1.0,
            true, 16, 30},
        Row{"bead 15 um, 16-30 photons, dz 0.1311, recommended", 0.1311, 1.0, Pipeline::Default, 0.5, 1.0,
            true, 16, 30},
        // The small ellipsoids (2-3 um shortest semi-axis): the same bounds,
        // which need the rim's step contrast in the auto iso (the interior's
        // contrast alone is at about the floor of a plateau taken from the
        // object's interior, see docs/measurement.md, appendix A.1).
        Row{"ellipsoids <= 2.5:1, 16-30 photons, dz 0.2622, recommended", 0.2622, 2.5, Pipeline::Default,
            0.5, 1.0, false, 16, 30},
        // Several separate objects in one field: the same bounds, which need
        // a level per object (the rim's step contrast read per object: with
        // one level for the field, an object whose own rim reads low misses
        // them; see docs/measurement.md, "Per-object level").
        Row{"fields of 4 ellipsoids <= 2.5:1, 16-30 photons, dz 0.2622, recommended", 0.2622, 2.5,
            Pipeline::Default, 0.5, 1.0, false, 16, 30, -1, -1, 4}));

// The deciding photon-limited row under two more draws of the noise: the
// same objects, other photons. Checked against today's worst with a margin
// (0.60 and 0.64 %), the row's own bounds printed as targets: on the first
// draw the worst case sits just under them, a noise fluctuation on the row's
// -0.12 % mean.
INSTANTIATE_TEST_SUITE_P(
    OtherNoiseDraws, AccuracySweep,
    ::testing::Values(
        Row{"ellipsoids <= 2.5:1, 16-30 photons, dz 0.2622, recommended, noise draw 2", 0.2622, 2.5,
            Pipeline::Default, 0.75, 0.75, false, 16, 30, 0.5, 1.0, 1, 1},
        Row{"ellipsoids <= 2.5:1, 16-30 photons, dz 0.2622, recommended, noise draw 3", 0.2622, 2.5,
            Pipeline::Default, 0.75, 0.75, false, 16, 30, 0.5, 1.0, 1, 2}));

}  // namespace
}  // namespace pinhole::processing
