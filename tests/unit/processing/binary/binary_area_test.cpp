// The binary measurer's parts: the direction weights, the area rules, the
// streaming labelling and crossing counts (against brute force), and
// marching cubes on a mask. Accuracy over many shapes: binary_area_sweep_test.
#include "pinhole/processing/binary_area.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "binary/spherical_voronoi.hpp"
#include "pinhole/processing/mask_surface.hpp"
#include "support/binary_phantom.hpp"

namespace pinhole::processing {
namespace {

using testing::BinaryPhantom;

constexpr VoxelSize kReportVoxel{0.1946, 0.1946, 0.2622};
constexpr VoxelSize kCubicVoxel{1, 1, 1};
constexpr double kPi = std::numbers::pi;

std::vector<binary::UnitVector> sphere_points(int rings) {
  // Equal-area rings in z, 2 * rings points each: the plane errors' RMS by quadrature.
  std::vector<binary::UnitVector> p;
  for (int i = 0; i < rings; ++i) {
    const double z = -1 + (i + 0.5) * 2.0 / rings, r = std::sqrt(1 - z * z);
    for (int j = 0; j < 2 * rings; ++j) {
      const double phi = (j + 0.5) * kPi / rings;
      p.push_back({r * std::cos(phi), r * std::sin(phi), z});
    }
  }
  return p;
}

TEST(SphericalVoronoi, OctahedronAndCubeLatticeTileTheSphere) {
  const std::vector<binary::UnitVector> octahedron{{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                                   {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  for (double a : binary::spherical_voronoi_areas(octahedron)) EXPECT_NEAR(a, 4 * kPi / 6, 1e-12);
  std::vector<binary::UnitVector> steps;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        if (x == 0 && y == 0 && z == 0) continue;
        const double n = std::sqrt(double(x * x + y * y + z * z));
        steps.push_back({x / n, y / n, z / n});
      }
  double total = 0;
  for (double a : binary::spherical_voronoi_areas(steps)) total += a;
  EXPECT_NEAR(total, 4 * kPi, 1e-9);
  EXPECT_THROW(binary::spherical_voronoi_areas({{0, 0, 1}, {0, 0, 1}, {1, 0, 0}}),
               std::invalid_argument);
  EXPECT_THROW(binary::spherical_voronoi_areas({{0, 0, 1}, {0, 0, -1}}), std::invalid_argument);
}

TEST(CroftonWeights, SumToOneSymmetricAndVoronoiOnCubesAsPublished) {
  for (const VoxelSize& v : {kReportVoxel, kCubicVoxel}) {
    for (auto d : {CroftonDirections::Lattice13, CroftonDirections::Lattice33}) {
      for (auto w : {CroftonWeights::MeanSquare, CroftonWeights::Voronoi}) {
        const FamilyWeights weights = crofton_weights(v, d, w);
        double sum = 0;
        for (int f = 0; f < kLineFamilies; ++f) {
          EXPECT_GE(weights[f], 0);
          if (d == CroftonDirections::Lattice13 && f >= kNeighbourhoodFamilies) {
            EXPECT_EQ(weights[f], 0);
          }
          sum += weights[f];
        }
        EXPECT_NEAR(sum, 1, 1e-12);
        EXPECT_NEAR(weights[0], weights[1], 1e-12);  // dx == dy: x and y alike
        EXPECT_NEAR(weights[5], weights[7], 1e-12);  // (1, 0, 1) and (0, 1, 1)
        EXPECT_NEAR(weights[9], weights[12], 1e-12);
      }
    }
  }
  // The solid angles of the 3x3x3 neighbourhood's cells on cubic voxels
  // (Ohser and Muecklich's 13-direction weights).
  const FamilyWeights v13 =
      crofton_weights(kCubicVoxel, CroftonDirections::Lattice13, CroftonWeights::Voronoi);
  EXPECT_NEAR(v13[0], 2 * 0.04577789120476, 1e-9);
  EXPECT_NEAR(v13[3], 2 * 0.03698062787608, 1e-9);
  EXPECT_NEAR(v13[9], 2 * 0.03519563978232, 1e-9);
  EXPECT_THROW(crofton_weights({0, 1, 1}, CroftonDirections::Lattice13, CroftonWeights::Voronoi),
               std::invalid_argument);
}

TEST(CroftonWeights, RmsPlaneErrorMatchesQuadratureAndMeanSquareBeatsVoronoi) {
  const std::vector<binary::UnitVector> normals = sphere_points(200);
  for (const VoxelSize& v : {kReportVoxel, kCubicVoxel}) {
    for (auto d : {CroftonDirections::Lattice13, CroftonDirections::Lattice33}) {
      const FamilyWeights ms = crofton_weights(v, d, CroftonWeights::MeanSquare);
      const FamilyWeights vor = crofton_weights(v, d, CroftonWeights::Voronoi);
      for (const FamilyWeights* w : {&ms, &vor}) {
        double sum2 = 0;
        for (const auto& n : normals) sum2 += std::pow(crofton_plane_error(v, *w, n), 2);
        // The quadrature converges as 1 / rings (the kinks of |n . u|), from below.
        const double closed = crofton_rms_plane_error(v, *w),
                     quadrature = std::sqrt(sum2 / normals.size());
        EXPECT_GE(closed, quadrature);
        EXPECT_NEAR(closed, quadrature, 0.02 * closed);
      }
      EXPECT_LT(crofton_rms_plane_error(v, ms), crofton_rms_plane_error(v, vor));
    }
  }
  // 33 families sample the sphere better than 13, on either lattice.
  for (const VoxelSize& v : {kReportVoxel, kCubicVoxel}) {
    EXPECT_LT(crofton_rms_plane_error(
                  v, crofton_weights(v, CroftonDirections::Lattice33, CroftonWeights::MeanSquare)),
              crofton_rms_plane_error(
                  v, crofton_weights(v, CroftonDirections::Lattice13, CroftonWeights::MeanSquare)));
  }
}

TEST(CroftonWeights, PlaneErrorRangeBoundsEverySampledPlaneAndIsReached) {
  const std::vector<binary::UnitVector> normals = sphere_points(150);
  for (const VoxelSize& v : {kReportVoxel, kCubicVoxel}) {
    for (auto d : {CroftonDirections::Lattice13, CroftonDirections::Lattice33}) {
      for (auto w : {CroftonWeights::MeanSquare, CroftonWeights::Voronoi}) {
        const FamilyWeights weights = crofton_weights(v, d, w);
        const PlaneErrorRange range = crofton_plane_error_range(v, weights);
        EXPECT_DOUBLE_EQ(crofton_plane_error(v, weights, range.lowest_normal), range.lowest);
        double highest = -1;
        for (const auto& n : normals) {
          const double e = crofton_plane_error(v, weights, n);
          EXPECT_GE(e, range.lowest - 1e-12);
          EXPECT_LE(e, range.highest + 1e-12);
          highest = std::max(highest, e);
        }
        EXPECT_NEAR(highest, range.highest, 0.002);  // the sampling comes close to it
      }
    }
  }
  // On cubic voxels, the classic rule's worst plane is the one facing an axis.
  const FamilyWeights classic =
      crofton_weights(kCubicVoxel, CroftonDirections::Lattice13, CroftonWeights::Voronoi);
  EXPECT_NEAR(crofton_plane_error_range(kCubicVoxel, classic).lowest,
              crofton_plane_error(kCubicVoxel, classic, {0, 0, 1}), 1e-12);
}

// Pushes a phantom through the binary measurer.
BinaryMeasurement measure(const BinaryPhantom& p, BinaryMeasureSettings settings = {}) {
  BinaryMeasurer m(p.grid, p.step_z_um, settings);
  for (int k = 0; k < p.grid.depth; ++k) m.push(k, testing::slice_view(p, k));
  return m.result();
}

BinaryPhantom empty_phantom(int w, int h, int d, const VoxelSize& v) {
  BinaryPhantom p;
  p.grid = Grid{w, h, d, v[0], v[1]};
  p.step_z_um = v[2];
  p.slices.assign(d, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h, 0));
  return p;
}

void set(BinaryPhantom& p, int x, int y, int z) {
  p.slices[z][y * p.grid.width + x] = 255;
}

TEST(BinaryMeasurer, OneVoxelCrossesEveryFamilyTwiceAndHasSixFaces) {
  BinaryPhantom p = empty_phantom(5, 4, 3, kReportVoxel);
  set(p, 2, 1, 1);
  const BinaryMeasurement r = measure(p, {.method = BinaryAreaMethod::ExposedFaces});
  ASSERT_EQ(r.objects.size(), 1u);
  for (std::int64_t c : r.objects[0].crossings) EXPECT_EQ(c, 2);
  const auto [dx, dy, dz] = kReportVoxel;
  EXPECT_NEAR(r.objects[0].area_um2, 2 * (dx * dy + dy * dz + dx * dz), 1e-12);
  EXPECT_NEAR(r.objects[0].volume_um3, dx * dy * dz, 1e-15);
  EXPECT_EQ(r.objects[0].voxels, 1u);
  EXPECT_NEAR(r.objects[0].centroid_um[0], 2 * dx, 1e-12);
  EXPECT_NEAR(r.objects[0].bbox_min_um[2], 0.5 * dz, 1e-12);
  EXPECT_NEAR(r.objects[0].bbox_max_um[2], 1.5 * dz, 1e-12);
  EXPECT_FALSE(r.objects[0].touches_border);
}

TEST(BinaryMeasurer, ExposedFacesOfABoxTouchingTheStackEdgesAreExact) {
  // The box fills the stack: its outer faces are crossings into the padding.
  BinaryPhantom p = empty_phantom(7, 5, 4, kReportVoxel);
  for (auto& s : p.slices) std::fill(s.begin(), s.end(), 1);
  const BinaryMeasurement r = measure(p, {.method = BinaryAreaMethod::ExposedFaces});
  ASSERT_EQ(r.objects.size(), 1u);
  const double a = 7 * 0.1946, b = 5 * 0.1946, c = 4 * 0.2622;
  EXPECT_NEAR(r.objects[0].area_um2, 2 * (a * b + b * c + a * c), 1e-9);
  EXPECT_TRUE(r.objects[0].touches_border);
  EXPECT_EQ(r.objects[0].voxels, 7u * 5 * 4);
}

// Brute force: 26-connected components by flood fill, and each in-out pair
// (p, p + step) of the padded stack counted for the in-voxel's component.
struct BruteForce {
  std::vector<int> label;                                          // 0 = out
  std::vector<std::array<std::int64_t, kLineFamilies>> crossings;  // per label - 1, in raster order
};

BruteForce brute_force(const BinaryPhantom& p) {
  const int w = p.grid.width, h = p.grid.height, d = p.grid.depth;
  auto in = [&](int x, int y, int z) {
    return x >= 0 && y >= 0 && z >= 0 && x < w && y < h && z < d && p.slices[z][y * w + x] != 0;
  };
  auto index = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * h + y) * w + x; };
  BruteForce b;
  b.label.assign(static_cast<std::size_t>(w) * h * d, 0);
  int next = 0;
  for (int z = 0; z < d; ++z)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (!in(x, y, z) || b.label[index(x, y, z)]) continue;
        b.label[index(x, y, z)] = ++next;
        std::vector<std::array<int, 3>> stack{{x, y, z}};
        while (!stack.empty()) {
          const auto [cx, cy, cz] = stack.back();
          stack.pop_back();
          for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int nx = cx + dx, ny = cy + dy, nz = cz + dz;
                if (in(nx, ny, nz) && !b.label[index(nx, ny, nz)]) {
                  b.label[index(nx, ny, nz)] = next;
                  stack.push_back({nx, ny, nz});
                }
              }
        }
      }
  b.crossings.assign(next, {});
  for (int f = 0; f < kLineFamilies; ++f) {
    const LatticeStep s = line_families()[f];
    for (int z = -1; z <= d; ++z)
      for (int y = -2; y < h + 2; ++y)
        for (int x = -2; x < w + 2; ++x) {
          const bool a = in(x, y, z), c = in(x + s.dx, y + s.dy, z + s.dz);
          if (a == c) continue;
          const auto [ix, iy, iz] =
              a ? std::array{x, y, z} : std::array{x + s.dx, y + s.dy, z + s.dz};
          ++b.crossings[b.label[index(ix, iy, iz)] - 1][f];
        }
  }
  return b;
}

TEST(BinaryMeasurer, ComponentsAndCrossingsMatchBruteForceOnRandomMasks) {
  std::mt19937_64 rng(7);
  for (double density : {0.08, 0.3, 0.6}) {
    BinaryPhantom p = empty_phantom(70, 13, 9, kReportVoxel);  // rows over a word
    std::bernoulli_distribution in(density);
    for (auto& s : p.slices)
      for (auto& v : s) v = in(rng) ? 1 : 0;
    const BruteForce b = brute_force(p);
    const BinaryMeasurement r = measure(p);
    ASSERT_EQ(r.objects.size(), b.crossings.size()) << density;
    for (std::size_t o = 0; o < r.objects.size(); ++o) {
      EXPECT_EQ(r.objects[o].id, int(o) + 1);
      for (int f = 0; f < kLineFamilies; ++f) {
        ASSERT_EQ(r.objects[o].crossings[f], b.crossings[o][f])
            << "density " << density << " object " << o << " family " << f;
      }
    }
  }
}

TEST(BinaryMeasurer, CornerContactJoinsObjectsRasterOrderAndSmallObjects) {
  BinaryPhantom p = empty_phantom(8, 8, 6, kCubicVoxel);
  set(p, 1, 1, 1);
  set(p, 2, 2, 2);                              // corner contact: the same object
  set(p, 6, 1, 1);                              // alone, later in raster order than (1, 1, 1)
  for (int x = 3; x < 6; ++x) set(p, x, 6, 4);  // 3 voxels, then the last
  BinaryMeasurement r = measure(p);
  ASSERT_EQ(r.objects.size(), 3u);
  EXPECT_EQ(r.objects[0].voxels, 2u);
  EXPECT_NEAR(r.objects[0].centroid_um[0], 1.5, 1e-12);
  EXPECT_EQ(r.objects[1].voxels, 1u);
  EXPECT_NEAR(r.objects[1].centroid_um[0], 6, 1e-12);
  EXPECT_EQ(r.objects[2].voxels, 3u);
  r = measure(p, {.min_object_um3 = 2});
  EXPECT_EQ(r.objects.size(), 2u);
  EXPECT_EQ(r.small_objects, 1);
  EXPECT_EQ(r.objects[1].id, 2);
}

TEST(BinaryMeasurer, LevelAppliesTo16BitAndStridedRows) {
  const int w = 6, h = 4, stride = 9;
  std::vector<std::uint16_t> pixels(static_cast<std::size_t>(stride) * h, 7);
  pixels[1 * stride + 2] = 999;
  pixels[1 * stride + 3] = 1000;  // in at level 999.5 (and at 1000)
  pixels[2 * stride + 3] = 65535;
  BinaryMeasurer m(Grid{w, h, 1, 0.5, 0.5}, 0.5, {.level = 999.5});
  m.push(0, SliceView{w, h, 16, pixels.data(), stride * sizeof(std::uint16_t)});
  ASSERT_TRUE(m.complete());
  const BinaryMeasurement r = m.result();
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_EQ(r.objects[0].voxels, 2u);
  EXPECT_TRUE(r.objects[0].touches_border);  // a one-slice stack: every voxel is on it
}

TEST(BinaryMeasurer, RefusesBadGridsSlicesAndOrder) {
  const VoxelSize v = kReportVoxel;
  EXPECT_THROW(BinaryMeasurer(Grid{0, 4, 4, v[0], v[1]}, v[2], {}), std::invalid_argument);
  EXPECT_THROW(BinaryMeasurer(Grid{4, 4, 4, v[0], v[1]}, 0, {}), std::invalid_argument);
  EXPECT_THROW(BinaryMeasurer(Grid{4, 4, 4, v[0], v[1]}, v[2], {.level = NAN}),
               std::invalid_argument);
  BinaryMeasurer m(Grid{4, 4, 2, v[0], v[1]}, v[2], {});
  std::vector<std::uint8_t> pixels(16, 1);
  EXPECT_THROW(m.push(1, SliceView{4, 4, 8, pixels.data(), 0}), std::invalid_argument);
  EXPECT_THROW(m.push(0, SliceView{4, 3, 8, pixels.data(), 0}), std::invalid_argument);
  EXPECT_THROW(m.push(0, SliceView{4, 4, 12, pixels.data(), 0}), std::invalid_argument);
  m.push(0, SliceView{4, 4, 8, pixels.data(), 0});
  EXPECT_THROW(m.result(), std::logic_error);
  m.push(1, SliceView{4, 4, 8, pixels.data(), 0});
  EXPECT_THROW(m.push(2, SliceView{4, 4, 8, pixels.data(), 0}), std::invalid_argument);
  EXPECT_EQ(m.result().objects.size(), 1u);
}

TEST(BinaryMeasurer, CroftonBallWithinHalfAPercentFacesFiftyHigh) {
  std::mt19937_64 rng(3);
  testing::Ellipsoid ball;
  ball.semi_axes_um = {3, 3, 3};
  const BinaryPhantom p = testing::voxelise_alone(ball, kReportVoxel, rng);
  const double area = 4 * kPi * 9;
  EXPECT_NEAR(measure(p).objects[0].area_um2 / area, 1, 0.005);
  EXPECT_NEAR(measure(p, {.method = BinaryAreaMethod::ExposedFaces}).objects[0].area_um2 / area,
              1.5, 0.02);
}

TEST(BinaryAreaMethod, NamesRoundTrip) {
  for (auto m : {BinaryAreaMethod::Crofton, BinaryAreaMethod::ExposedFaces}) {
    EXPECT_EQ(parse_binary_area_method(to_string(m)), m);
  }
  EXPECT_FALSE(parse_binary_area_method("crofton-13"));
}

TEST(MaskSurfaceMeasurer, IsMarchingCubesOnTheMaskAt127_5WithoutPrefilter) {
  std::mt19937_64 rng(5);
  testing::Ellipsoid e;
  e.semi_axes_um = {2.5, 2, 1.5};
  e.rotation = testing::random_rotation(rng);
  const BinaryPhantom p = testing::voxelise_alone(e, kReportVoxel, rng);
  // The same mask as 0 / 1, 16-bit: binarised to the 0 / 255 the direct run sees.
  MaskSurfaceMeasurer mask(p.grid, p.step_z_um);
  MeasureSettings s;
  s.iso = 127.5;
  s.prefilter = Prefilter::None;
  StreamingMeasurer direct(p.grid, s);
  std::vector<std::uint16_t> ones(p.slices[0].size());
  for (int k = 0; k < p.grid.depth; ++k) {
    for (std::size_t i = 0; i < ones.size(); ++i) ones[i] = p.slices[k][i] ? 1 : 0;
    mask.push(k, SliceView{p.grid.width, p.grid.height, 16, ones.data(), 0});
    direct.push(k, k * p.step_z_um, testing::slice_view(p, k));
  }
  ASSERT_EQ(mask.result().objects.size(), 1u);
  EXPECT_EQ(mask.result().objects[0].area_um2, direct.result().objects[0].area_um2);
  EXPECT_EQ(mask.result().objects[0].volume_um3, direct.result().objects[0].volume_um3);
  EXPECT_THROW(MaskSurfaceMeasurer(p.grid, p.step_z_um, INFINITY), std::invalid_argument);
}

TEST(EllipsoidArea, TriaxialMatchesNumericIntegral) {
  // The sweep's truth: Legendre's form against a midpoint rule over the
  // (theta, phi) parametrisation.
  for (const std::array<double, 3>& s :
       {std::array<double, 3>{6, 4, 2}, {3, 2.2, 2}, {6, 2.5, 2}}) {
    const int nt = 1500, np = 3000;
    double area = 0;
    for (int i = 0; i < nt; ++i) {
      const double t = (i + 0.5) * kPi / nt, st = std::sin(t), ct = std::cos(t);
      for (int j = 0; j < np; ++j) {
        const double f = (j + 0.5) * 2 * kPi / np, sf = std::sin(f), cf = std::cos(f);
        const double nx = s[1] * s[2] * st * st * cf, ny = s[0] * s[2] * st * st * sf,
                     nz = s[0] * s[1] * st * ct;
        area += std::sqrt(nx * nx + ny * ny + nz * nz);
      }
    }
    area *= (kPi / nt) * (2 * kPi / np);
    EXPECT_NEAR(testing::ellipsoid_area(s) / area, 1, 1e-6);
  }
}

}  // namespace
}  // namespace pinhole::processing
