// Area and volume of binary (voxelised) ellipsoids against analytic truth:
// the binary measurer's Crofton rules, exposed faces and marching cubes on
// the mask, over 64 orientations or sizes per row, on the report's voxels
// and on cubic ones. Prints the tables of docs/measurement.md, "Binary masks":
//   build/tests/unit/processing/processing_binary_area_sweep_test | grep '^|'
// (every estimator of every row: grep '^detail'; every case too with
// PINHOLE_SWEEP_CASES=1).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "pinhole/processing/binary_area.hpp"
#include "pinhole/processing/mask_surface.hpp"
#include "support/binary_phantom.hpp"
#include "support/error_summary.hpp"

namespace pinhole::processing {
namespace {

using testing::BinaryPhantom;
using testing::Ellipsoid;
using testing::ErrorSummary;

enum class Shapes { Balls, Ellipsoids, Prolate, Oblate };

struct Row {
  const char* name;
  Shapes shapes;
  VoxelSize voxel;
};

constexpr VoxelSize kReportVoxel{0.1946, 0.1946, 0.2622};
constexpr VoxelSize kCubicVoxel{0.1946, 0.1946, 0.1946};
constexpr int kCases = 64;
constexpr double kCroftonBoundPct = 2.0;  // worst |area error| of binary-crofton
// A voxel count's error is the lattice's: its sd is about a tenth of a
// percent for these sizes (the smallest are 3 000 voxels), its worst in 64
// cases a few times that.
constexpr double kVolumeBoundPct = 0.75;

// The estimators of a row, in table order: the recommended rule first.
struct Estimator {
  const char* name;
  AreaRule rule{};  // unused by marching cubes
};
constexpr int kMarchingCubes = 5;

std::vector<Estimator> estimators(const VoxelSize& v) {
  using D = CroftonDirections;
  using W = CroftonWeights;
  return {{"binary-crofton (33 families, mean-square weights)",
           crofton_area_rule(v, D::Lattice33, W::MeanSquare)},
          {"Crofton, 33 families, Voronoi weights", crofton_area_rule(v, D::Lattice33, W::Voronoi)},
          {"Crofton, 13 families, mean-square weights",
           crofton_area_rule(v, D::Lattice13, W::MeanSquare)},
          {"Crofton, 13 families, Voronoi weights", crofton_area_rule(v, D::Lattice13, W::Voronoi)},
          {"binary-faces (exposed faces)", exposed_faces_area_rule(v)},
          {"marching cubes on the mask", {}}};
}

// Case i of a row (rng advances the same way for every row).
Ellipsoid sweep_ellipsoid(Shapes shapes, int i, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Ellipsoid e;
  e.rotation = testing::random_rotation(rng);
  const double a = u(rng), b = u(rng);
  switch (shapes) {
    case Shapes::Balls: {
      const double r = 2 + 4 * (i + a) / kCases;
      e.semi_axes_um = {r, r, r};
      break;
    }
    case Shapes::Ellipsoids: {
      // Ratio stratified over 1..3, shortest semi-axis 2 um up to what keeps
      // the longest within 6 um, the middle one anywhere between.
      const double ratio = 1 + 2 * (i + a) / kCases;
      const double shortest = 2 + (6 / ratio - 2) * b;
      const double longest = shortest * ratio;
      e.semi_axes_um = {longest, shortest + (longest - shortest) * u(rng), shortest};
      break;
    }
    case Shapes::Prolate:
      e.semi_axes_um = {6, 2, 2};
      break;
    case Shapes::Oblate:
      e.semi_axes_um = {6, 6, 2};
      break;
  }
  return e;
}

// What the direction sampling alone costs, per rule: the RMS error over
// planes of random orientation and the worst planes (both exact).
TEST(BinaryAreaRules, PlaneErrorsTable) {
  std::printf(
      "| rule | voxel um | RMS plane error %% | plane error range %% | lowest at normal |\n"
      "|---|---|---|---|---|\n");
  for (const VoxelSize& v : {kReportVoxel, kCubicVoxel}) {
    for (auto d : {CroftonDirections::Lattice33, CroftonDirections::Lattice13}) {
      for (auto w : {CroftonWeights::MeanSquare, CroftonWeights::Voronoi}) {
        const FamilyWeights weights = crofton_weights(v, d, w);
        const PlaneErrorRange range = crofton_plane_error_range(v, weights);
        const auto& n = range.lowest_normal;
        std::printf(
            "| %s families, %s weights | %.4g x %.4g x %.4g | %.2f | %+.1f .. %+.1f | "
            "(%.2f, %.2f, %.2f) |\n",
            d == CroftonDirections::Lattice33 ? "33" : "13",
            w == CroftonWeights::MeanSquare ? "mean-square" : "Voronoi", v[0], v[1], v[2],
            100 * crofton_rms_plane_error(v, weights), 100 * range.lowest, 100 * range.highest,
            std::abs(n[0]), std::abs(n[1]), std::abs(n[2]));
        // Every rule is unbiased over random planes, and no plane is off by 15 %.
        EXPECT_LT(range.lowest, 0);
        EXPECT_GT(range.highest, 0);
        EXPECT_GT(range.lowest, -0.15);
        EXPECT_LT(range.highest, 0.15);
      }
    }
  }
}

class BinaryAreaSweep : public ::testing::TestWithParam<Row> {};

TEST_P(BinaryAreaSweep, CroftonWithinBoundFacesAndMarchingCubesFarOff) {
  const Row& row = GetParam();
  const bool print_cases = std::getenv("PINHOLE_SWEEP_CASES") != nullptr;
  const std::vector<Estimator> rules = estimators(row.voxel);
  std::vector<ErrorSummary> area;
  for (const Estimator& e : rules) area.push_back({e.name});
  ErrorSummary volume{"voxel count"}, mc_volume{"marching cubes"};
  std::mt19937_64 rng(1998);
  for (int i = 0; i < kCases; ++i) {
    Ellipsoid e = sweep_ellipsoid(row.shapes, i, rng);
    const BinaryPhantom p = testing::voxelise_alone(e, row.voxel, rng);
    BinaryMeasurer binary(p.grid, p.step_z_um, {});
    MaskSurfaceMeasurer mc(p.grid, p.step_z_um);
    for (int k = 0; k < p.grid.depth; ++k) {
      binary.push(k, testing::slice_view(p, k));
      mc.push(k, testing::slice_view(p, k));
    }
    const BinaryMeasurement b = binary.result();
    const MeasurementResult m = mc.result();
    ASSERT_EQ(b.objects.size(), 1u);
    ASSERT_EQ(m.objects.size(), 1u);
    const double true_area = testing::ellipsoid_area(e.semi_axes_um);
    const double true_volume = testing::ellipsoid_volume(e.semi_axes_um);
    EXPECT_DOUBLE_EQ(b.objects[0].area_um2, [&] {
      double a = 0;
      for (int f = 0; f < kLineFamilies; ++f)
        a += rules[0].rule[f] * double(b.objects[0].crossings[f]);
      return a;
    }());
    std::vector<double> errors;
    for (int r = 0; r < int(rules.size()); ++r) {
      double a = m.objects[0].area_um2;
      if (r != kMarchingCubes) {
        a = 0;
        for (int f = 0; f < kLineFamilies; ++f)
          a += rules[r].rule[f] * double(b.objects[0].crossings[f]);
      }
      errors.push_back(100 * (a / true_area - 1));
      area[r].add(errors.back());
    }
    volume.add(100 * (b.objects[0].volume_um3 / true_volume - 1));
    mc_volume.add(100 * (m.objects[0].volume_um3 / true_volume - 1));
    if (print_cases) {
      std::printf(
          "case %2d semi-axes %.3f %.3f %.3f: crofton %+.3f%% faces %+.3f%% mc %+.3f%% volume "
          "%+.3f%%\n",
          i, e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2], errors[0], errors[4],
          errors[kMarchingCubes], 100 * (b.objects[0].volume_um3 / true_volume - 1));
    }
  }
  // Every estimator, then the row of the docs' table (worst |error| / mean, %).
  const std::string name =
      std::string(row.name) + ", dz " + std::to_string(row.voxel[2]).substr(0, 6);
  for (const ErrorSummary& e : area) {
    std::printf("detail | %s | %s | %d | %.3f | %+.3f |\n", name.c_str(), e.name, e.n, e.worst,
                e.mean());
  }
  static bool header = false;
  if (!std::exchange(header, true)) {
    std::printf(
        "| phantoms (64 each) | binary-crofton | classic Crofton (13, Voronoi) | binary-faces | "
        "MC on the mask | volume, voxel count | volume, MC on the mask |\n"
        "|---|---|---|---|---|---|---|\n");
  }
  std::printf("| %s |", name.c_str());
  for (const ErrorSummary* e :
       {&area[0], &area[3], &area[4], &area[kMarchingCubes], &volume, &mc_volume}) {
    std::printf(" %.3f / %+.3f |", e->worst, e->mean());
  }
  std::printf("\n");
  EXPECT_LE(area[0].worst, kCroftonBoundPct);
  EXPECT_LE(volume.worst, kVolumeBoundPct);
  // The references are far off: their mean errors are several times the bound.
  EXPECT_GT(area[4].mean(), 4 * kCroftonBoundPct);
  EXPECT_GT(area[kMarchingCubes].mean(), 2 * kCroftonBoundPct);
}

INSTANTIATE_TEST_SUITE_P(
    Rows, BinaryAreaSweep,
    ::testing::Values(Row{"balls r 2-6 um", Shapes::Balls, kReportVoxel},
                      Row{"ellipsoids <= 3:1, 2-6 um", Shapes::Ellipsoids, kReportVoxel},
                      Row{"prolate 6 x 2 x 2 um", Shapes::Prolate, kReportVoxel},
                      Row{"oblate 6 x 6 x 2 um", Shapes::Oblate, kReportVoxel},
                      Row{"balls r 2-6 um", Shapes::Balls, kCubicVoxel},
                      Row{"ellipsoids <= 3:1, 2-6 um", Shapes::Ellipsoids, kCubicVoxel},
                      Row{"prolate 6 x 2 x 2 um", Shapes::Prolate, kCubicVoxel},
                      Row{"oblate 6 x 6 x 2 um", Shapes::Oblate, kCubicVoxel}));

}  // namespace
}  // namespace pinhole::processing
