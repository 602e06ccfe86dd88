// The ellipse-fit cumulative space on rendered ellipsoids against their
// analytic volume and area, over sizes, shapes and orientations, two z steps,
// and two kinds of data: partial volume alone (the threshold half way up is
// then unbiased, so what is left is the method's own error), and through the
// confocal PSF with photon noise (the half-maximum surface of a blurred
// object lies inside it, by up to 3 % of the volume for the 1.5 um balls).
// Union holds intersection always, the truth lies between them up to the
// fits' own error, the errors are tabulated, and on the coarse z step the
// spline between planes reduces the method's error.
//
// The table in docs/measurement.md ("Segmentation (the report's methods)") is
// this test's output:
//   build/tests/unit/processing/processing_ellipse_fit_measurer_test --gtest_filter='*Table*'
#include "pinhole/processing/ellipse_fit_measurer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "support/measure_phantom.hpp"
#include "support/phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::Phantom;
using testing::PhantomSpec;

struct Case {
  std::array<double, 3> semi_axes_um;
  double step_z_um;
  bool confocal;       // through the PSF with photon noise, or partial volume alone
  std::uint64_t seed;  // orientation and noise
};

struct Rendered {
  Phantom phantom;
  Ellipsoid truth;
  double step_z_um;
};

// One ellipsoid, partial-volume sampled; `confocal`: then through the notes'
// confocal PSF, at 60 photons in its interior.
Rendered render_case(const Case& c) {
  std::mt19937_64 rng(c.seed);
  Ellipsoid e;
  e.semi_axes_um = c.semi_axes_um;
  e.rotation = testing::random_rotation(rng);
  const double reach = std::max({c.semi_axes_um[0], c.semi_axes_um[1], c.semi_axes_um[2]}) + 1.0;
  PhantomSpec spec;
  spec.pixel_x_um = spec.pixel_y_um = 0.1946;
  spec.step_z_um = c.step_z_um;
  spec.width = spec.height = int(std::ceil(2 * reach / spec.pixel_x_um)) + 1;
  spec.depth = int(std::ceil(2 * reach / c.step_z_um)) + 1;
  if (c.confocal) {
    spec.psf_sigma_xy_um = 0.106;
    spec.psf_sigma_z_um = 0.297;
    spec.photons_at_plateau = 60;
  }
  spec.noise_seed = c.seed;
  std::uniform_real_distribution<double> jitter(0, 1);
  e.center_um = {reach + jitter(rng) * spec.pixel_x_um, reach + jitter(rng) * spec.pixel_y_um,
                 reach + jitter(rng) * c.step_z_um};
  return {testing::render(spec, {e}), e, c.step_z_um};
}

struct Errors {
  double volume_pct = 0, area_pct = 0;
  int objects = 0;
};

Errors measure(const Rendered& r, EllipseCombine combine, bool spline) {
  EllipseFitSettings s;
  s.iso = 0.5 * (10 + 250);  // half way from the phantoms' background to their plateau
  s.combine = combine;
  s.spline = spline;
  s.min_object_um3 = 1.0;  // noise specks above the iso are not the object
  EllipseFitMeasurer m(r.phantom.grid, r.phantom.z_um.front(), r.step_z_um, s);
  for (int k = 0; k < r.phantom.grid.depth; ++k) m.push(k, testing::view_of(r.phantom, k));
  const MeasurementResult result = m.result();
  Errors e;
  e.objects = int(result.objects.size());
  if (result.objects.empty()) return e;
  const ObjectMeasurement& o = result.objects.front();
  e.volume_pct = 100 * (o.volume_um3 / testing::ellipsoid_volume(r.truth.semi_axes_um) - 1);
  e.area_pct = 100 * (o.area_um2 / testing::ellipsoid_area(r.truth.semi_axes_um) - 1);
  return e;
}

std::vector<Case> cases(double step_z_um, bool confocal) {
  const std::array<std::array<double, 3>, 6> shapes = {{{1.5, 1.5, 1.5},
                                                        {2.5, 2.5, 2.5},
                                                        {3.5, 3.5, 3.5},
                                                        {3.0, 2.0, 1.5},
                                                        {4.0, 2.5, 2.0},
                                                        {3.5, 1.8, 1.8}}};
  std::vector<Case> out;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    for (std::uint64_t seed : {1, 2})
      out.push_back({shapes[i], step_z_um, confocal, 100 * i + seed});
  }
  return out;
}

struct Summary {
  double mean_abs_volume = 0, worst_volume = 0, mean_abs_area = 0, worst_area = 0;
  void add(const Errors& e, int n) {
    mean_abs_volume += std::abs(e.volume_pct) / n;
    mean_abs_area += std::abs(e.area_pct) / n;
    if (std::abs(e.volume_pct) > std::abs(worst_volume)) worst_volume = e.volume_pct;
    if (std::abs(e.area_pct) > std::abs(worst_area)) worst_area = e.area_pct;
  }
};

// Every case in both combinations, with and without the spline: the ordering,
// and one summary row per (data, z step, combination, spline).
TEST(EllipseFitMeasurer, ErrorTableOnRenderedEllipsoids) {
  std::printf("%-9s %-7s %-13s %-6s %5s %12s %12s %12s %12s\n", "data", "z um", "combine", "spline",
              "cases", "|vol| mean %", "vol worst %", "|area| mean%", "area worst %");
  for (bool confocal : {false, true}) {
    for (double step : {0.2622, 0.6}) {
      const std::vector<Case> all = cases(step, confocal);
      Summary summary[2][2];  // [combine][spline]
      for (const Case& c : all) {
        const Rendered r = render_case(c);
        for (int spline = 0; spline < 2; ++spline) {
          const Errors u = measure(r, EllipseCombine::Union, spline);
          const Errors i = measure(r, EllipseCombine::Intersection, spline);
          ASSERT_EQ(u.objects, 1) << "semi-axes " << c.semi_axes_um[0] << " seed " << c.seed;
          ASSERT_EQ(i.objects, 1) << "semi-axes " << c.semi_axes_um[0] << " seed " << c.seed;
          // The same ellipses, combined two ways: union holds intersection.
          EXPECT_GE(u.volume_pct, i.volume_pct);
          // The truth in between, up to the fits' own error (and the blur's
          // inward shift of the surface, with the PSF).
          const double below = confocal ? -4.0 : -1.0;
          EXPECT_GT(u.volume_pct, below)
              << "union below the truth: " << c.semi_axes_um[0] << " seed " << c.seed;
          EXPECT_LT(i.volume_pct, 2.5)
              << "intersection above the truth: " << c.semi_axes_um[0] << " seed " << c.seed;
          summary[0][spline].add(u, int(all.size()));
          summary[1][spline].add(i, int(all.size()));
        }
      }
      for (int combine = 0; combine < 2; ++combine) {
        for (int spline = 0; spline < 2; ++spline) {
          const Summary& s = summary[combine][spline];
          std::printf("%-9s %-7.4g %-13s %-6s %5zu %12.2f %12.2f %12.2f %12.2f\n",
                      confocal ? "confocal" : "partial", step, combine ? "intersection" : "union",
                      spline ? "yes" : "no", all.size(), s.mean_abs_volume, s.worst_volume,
                      s.mean_abs_area, s.worst_area);
        }
      }
    }
  }
}

// On a z step three times the pixel the xy planes' slabs are coarse; the
// spline between the planes makes the body smooth and brings its numbers
// closer to the truth, in either combination.
TEST(EllipseFitMeasurer, SplineReducesTheErrorOnACoarseZStep) {
  const std::vector<Case> all = cases(0.6, false);
  for (EllipseCombine combine : {EllipseCombine::Union, EllipseCombine::Intersection}) {
    Summary plain, splined;
    for (const Case& c : all) {
      const Rendered r = render_case(c);
      plain.add(measure(r, combine, false), int(all.size()));
      splined.add(measure(r, combine, true), int(all.size()));
    }
    EXPECT_LT(splined.mean_abs_area, plain.mean_abs_area) << to_string(combine);
    EXPECT_LT(splined.mean_abs_volume, plain.mean_abs_volume) << to_string(combine);
  }
}

TEST(EllipseFitMeasurer, RefusesUnusableSettingsAndEarlyResults) {
  const Grid grid{8, 8, 4, 0.2, 0.2};
  EllipseFitSettings s;
  s.iso = 100;
  s.supersample = 0;
  EXPECT_THROW(EllipseFitMeasurer(grid, 0, 0.3, s), std::invalid_argument);
  s.supersample = 5;
  EXPECT_THROW(EllipseFitMeasurer(grid, 0, 0.3, s), std::invalid_argument);
  s.supersample = 2;
  EXPECT_THROW(EllipseFitMeasurer(grid, 0, 0, s), std::invalid_argument);
  EXPECT_THROW(EllipseFitMeasurer(Grid{8, 8, 4, 0, 0.2}, 0, 0.3, s), std::invalid_argument);
  s.iso = std::nan("");
  EXPECT_THROW(EllipseFitMeasurer(grid, 0, 0.3, s), std::invalid_argument);
  s.iso = 100;
  EllipseFitMeasurer m(grid, 0, 0.3, s);
  std::vector<std::uint8_t> pixels(64, 0);
  m.push(0, SliceView{8, 8, 8, pixels.data(), 0});
  EXPECT_FALSE(m.complete());
  EXPECT_THROW(m.result(), std::logic_error);
  EXPECT_THROW(m.push(0, SliceView{8, 8, 8, pixels.data(), 0}), std::invalid_argument);
}

// An iso below the background makes the whole stack one object: its
// cumulative space is refused once it would pass 2^30 cells, not allocated.
TEST(EllipseFitMeasurer, RefusesACumulativeSpaceTooLargeForMemory) {
  const int w = 512, h = 512, depth = 64;  // (514 * 4)^2 * 66 * 4 cells at supersample 4
  EllipseFitSettings s;
  s.iso = 0;
  s.supersample = 4;
  EllipseFitMeasurer m(Grid{w, h, depth, 0.2, 0.2}, 0, 0.3, s);
  std::vector<std::uint8_t> pixels(std::size_t(w) * h, 5);
  for (int k = 0; k < depth; ++k) m.push(k, SliceView{w, h, 8, pixels.data(), 0});
  try {
    m.result();
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("raise the iso or lower the supersampling"),
              std::string::npos)
        << e.what();
  }
}

TEST(EllipseFitMeasurer, ParsesCombinations) {
  EXPECT_EQ(parse_ellipse_combine("union"), EllipseCombine::Union);
  EXPECT_EQ(parse_ellipse_combine("intersection"), EllipseCombine::Intersection);
  EXPECT_FALSE(parse_ellipse_combine("max").has_value());
  EXPECT_EQ(to_string(EllipseCombine::Intersection), "intersection");
}

}  // namespace
}  // namespace pinhole::processing
