// What each local operator does to the marching cubes' numbers, as the
// report compared its Tables 2 and 3 (with and without the median): photon-
// limited ellipsoids (the notes' confocal PSF, 25 photons in the interior),
// each slice through the operator, then the measurer without a prefilter of
// its own, at the half-maximum level, with the PSF's blur correction; the
// volume is what the outer surface encloses (the noise's holes inside an
// unfiltered object would count as cavities otherwise). The
// rank operators order the volumes (minimum <= opening <= none <= closing <=
// maximum voxel for voxel, so the counts of voxels >= iso too), the median
// removes most of the noise's area excess, and the table is printed:
//   build/tests/unit/processing/processing_local_operator_accuracy_test
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "pinhole/processing/local_operator.hpp"
#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using testing::Phantom;

std::vector<std::pair<Phantom, Ellipsoid>> phantoms() {
  const std::array<std::array<double, 3>, 4> shapes = {
      {{2.0, 2.0, 2.0}, {3.0, 3.0, 3.0}, {3.0, 2.2, 1.6}, {2.6, 2.6, 1.8}}};
  std::vector<std::pair<Phantom, Ellipsoid>> out;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    for (std::uint64_t seed : {1, 2}) {
      std::mt19937_64 rng(10 * i + seed);
      testing::PhantomSpec spec;
      spec.width = spec.height = 44;
      spec.depth = 34;
      spec.psf_sigma_xy_um = 0.106;
      spec.psf_sigma_z_um = 0.297;
      spec.photons_at_plateau = 25;
      spec.noise_seed = 10 * i + seed;
      Ellipsoid e;
      e.center_um = {4.3, 4.2, 4.4};
      e.semi_axes_um = shapes[i];
      e.rotation = testing::random_rotation(rng);
      out.emplace_back(testing::render(spec, {e}), e);
    }
  }
  return out;
}

struct Row {
  std::string name;
  double volume_pct = 0, area_pct = 0;  // mean signed errors
  double mean_abs_volume = 0, mean_abs_area = 0;
};

TEST(LocalOperatorAccuracy, EffectOnTheMarchingCubesOnPhotonLimitedEllipsoids) {
  const auto cases = phantoms();
  std::vector<std::optional<LocalOperator>> operators = {std::nullopt};
  for (int k = 0; k <= int(LocalOperatorKind::Closing); ++k)
    operators.push_back(LocalOperator{LocalOperatorKind(k), 3});
  std::vector<Row> rows;
  // Per case, the voxels >= iso after each operator, in `operators` order.
  std::vector<std::vector<std::uint64_t>> voxels(cases.size());
  for (const auto& op : operators) {
    Row row;
    row.name = op ? to_string(*op) : "none";
    for (std::size_t c = 0; c < cases.size(); ++c) {
      const Phantom& ph = cases[c].first;
      MeasureSettings s;
      s.iso = 0.5 * (10 + 250);
      s.prefilter = Prefilter::None;
      s.blur_sigma_um = ph.blur_sigma_um;
      s.min_object_um3 = 1.0;
      StreamingMeasurer m(ph.grid, s);
      std::vector<std::uint8_t> filtered(std::size_t(ph.grid.width) * ph.grid.height);
      for (int k = 0; k < ph.grid.depth; ++k) {
        SliceView view = testing::view_of(ph, k);
        if (op) {
          apply_local_operator(*op, view, filtered.data());
          view.data = filtered.data();
        }
        m.push(k, ph.z_um[std::size_t(k)], view);
      }
      const MeasurementResult r = m.result();
      ASSERT_EQ(r.objects.size(), 1u) << row.name << " case " << c;
      const double v = 100 * (r.objects[0].enclosed_volume_um3 /
                                  testing::ellipsoid_volume(cases[c].second.semi_axes_um) -
                              1);
      const double a =
          100 * (r.objects[0].area_um2 / testing::ellipsoid_area(cases[c].second.semi_axes_um) - 1);
      const double n = double(cases.size());
      row.volume_pct += v / n;
      row.area_pct += a / n;
      row.mean_abs_volume += std::abs(v) / n;
      row.mean_abs_area += std::abs(a) / n;
      voxels[c].push_back(r.objects[0].voxels);
    }
    rows.push_back(row);
  }
  std::printf("%-12s %5s %12s %12s %12s %12s\n", "operator", "cases", "volume %", "|volume| %",
              "area %", "|area| %");
  for (const Row& r : rows) {
    std::printf("%-12s %5zu %12.2f %12.2f %12.2f %12.2f\n", r.name.c_str(), cases.size(),
                r.volume_pct, r.mean_abs_volume, r.area_pct, r.mean_abs_area);
  }
  // operators: none, mean, median, maximum, minimum, opening, closing.
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto& n = voxels[c];
    EXPECT_LE(n[4], n[5]) << "minimum <= opening, case " << c;
    EXPECT_LE(n[5], n[0]) << "opening <= none, case " << c;
    EXPECT_LE(n[0], n[6]) << "none <= closing, case " << c;
    EXPECT_LE(n[6], n[3]) << "closing <= maximum, case " << c;
  }
  // The report's finding, on the phantoms: the median takes most of the
  // noise's area excess away, and leaves the volume nearly where it was (a
  // rank filter rounds curved edges a little inwards).
  EXPECT_LT(rows[2].mean_abs_area, 0.5 * rows[0].mean_abs_area);
  EXPECT_LT(std::abs(rows[2].volume_pct - rows[0].volume_pct), 2.0);
  // A 3x3 grey dilation grows the object by about a pixel, an erosion shrinks it.
  EXPECT_GT(rows[3].volume_pct, rows[0].volume_pct + 5);
  EXPECT_LT(rows[4].volume_pct, rows[0].volume_pct - 5);
}

}  // namespace
}  // namespace pinhole::processing
