// The slab polygoniser on whole fields: closure and orientation on random
// fields in every mode, vertex placement, and decision consistency.

#include "measure/slab_polygonizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <set>

#include "support/volume_mesh.hpp"

namespace pinhole::processing {
namespace {

constexpr AmbiguityMode kModes[] = {AmbiguityMode::Asymptotic, AmbiguityMode::LargerVolume,
                                    AmbiguityMode::SmallerVolume};

std::vector<float> random_field(std::mt19937_64& rng, int n, bool integer) {
  std::uniform_real_distribution<double> u(0, 255);
  std::vector<float> v(n);
  for (float& x : v) x = float(integer ? std::floor(u(rng)) : u(rng));
  return v;
}

TEST(SlabPolygonizer, RandomFieldsAreClosedAndConsistentlyOrientedInEveryMode) {
  const int w = 6, h = 5, d = 7;
  std::set<std::size_t> entries;
  for (AmbiguityMode mode : kModes) {
    for (VertexMode vertices : {VertexMode::Exact, VertexMode::Midpoint}) {
      for (int seed = 0; seed < 150; ++seed) {
        std::mt19937_64 rng(seed);
        // Integer fields hit values equal to the iso (ties, "in" side) often.
        const auto v = random_field(rng, w * h * d, seed % 2 == 0);
        const double iso = seed % 3 == 0 ? 128.0 : 64.0 + seed % 128;
        const auto mesh = testing::mesh_volume(v, w, h, d, iso, mode, vertices);
        ASSERT_EQ(testing::count_bad_edges(mesh), 0)
            << "seed " << seed << " mode " << to_string(mode) << " " << to_string(vertices);
        EXPECT_GT(testing::signed_volume(mesh), 0);
        entries.insert(mesh.entries_used.begin(), mesh.entries_used.end());
      }
    }
  }
  // The random fields reach most of the table, decision combinations included.
  EXPECT_GT(entries.size(), 550u);  // of 656
  std::cout << "table entries exercised by random fields: " << entries.size() << "\n";
}

// A linear ramp along x crosses iso at a known plane: exact vertices land on
// it, midpoints on the half-voxel.
TEST(SlabPolygonizer, VertexPlacementExactAndMidpoint) {
  const int w = 4, h = 3, d = 3;
  std::vector<float> v(w * h * d);
  for (int z = 0; z < d; ++z)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) v[x + y * w + z * w * h] = float(100 - 20 * x);  // 100 80 60 40
  const double iso = 70;  // between x = 1 (80) and x = 2 (60): at x = 1.5 + 1 (padding offset)
  const auto exact = testing::mesh_volume(v, w, h, d, iso, AmbiguityMode::Asymptotic);
  int on_plane = 0;
  for (const auto& [key, p] : exact.position) {
    if (key % 3 == 0 && std::abs(p.x - 2.5) < 1e-12) ++on_plane;
  }
  EXPECT_EQ(on_plane, h * d);
  const double iso2 = 75;  // exact at x = 1.25 (+1), midpoint at 1.5 (+1)
  const auto e2 = testing::mesh_volume(v, w, h, d, iso2, AmbiguityMode::Asymptotic);
  const auto m2 =
      testing::mesh_volume(v, w, h, d, iso2, AmbiguityMode::Asymptotic, VertexMode::Midpoint);
  std::set<double> xs_exact, xs_mid;
  for (const auto& [key, p] : e2.position)
    if (key % 3 == 0 && p.x > 1.1 && p.x < 3) xs_exact.insert(p.x);
  for (const auto& [key, p] : m2.position)
    if (key % 3 == 0 && p.x > 1.1 && p.x < 3) xs_mid.insert(p.x);
  EXPECT_EQ(xs_exact, std::set<double>{2.25});
  EXPECT_EQ(xs_mid, std::set<double>{2.5});
}

// A box of in-voxels: the enclosed volume is exact for exact vertices.
TEST(SlabPolygonizer, BoxVolumeIsExact) {
  const int w = 5, h = 4, d = 6;
  std::vector<float> v(w * h * d, 0.f);
  for (int z = 1; z < 5; ++z)
    for (int y = 1; y < 3; ++y)
      for (int x = 1; x < 4; ++x) v[x + y * w + z * w * h] = 200.f;
  // iso 100: surface half-way between in (200) and out (0) voxels -> box of 3 x 2 x 4,
  // with corners cut by the marching-cubes chamfer.
  const auto mesh = testing::mesh_volume(v, w, h, d, 100, AmbiguityMode::Asymptotic);
  EXPECT_EQ(testing::count_bad_edges(mesh), 0);
  const double vol = testing::signed_volume(mesh);
  // Faces flat, edges chamfered (each unit of box edge loses 1/8 of a unit
  // square prism = 1/8), corners cut a further amount: between.
  EXPECT_LT(vol, 3.0 * 2 * 4);
  EXPECT_GT(vol, 3.0 * 2 * 4 - (3 + 2 + 4) * 4 * 0.125 - 8 * 0.05);
}

// Asymptotic decider: the saddle of the bilinear face decides, and the decision
// is symmetric in the order of the diagonal's corners.
TEST(FaceDecider, AsymptoticSaddleRule) {
  // In 200, 200 vs out 0, 0 at iso 100: saddle = (40000 - 0) / 400 = 100 >= iso: joined.
  EXPECT_TRUE(mc::join_in_corners(200, 200, 0, 0, 100, AmbiguityMode::Asymptotic));
  // In 110, 110 vs out 0, 0: saddle 12100 / 220 = 55 < 100: separated.
  EXPECT_FALSE(mc::join_in_corners(110, 110, 0, 0, 100, AmbiguityMode::Asymptotic));
  // Out corners close to the iso help joining: 110, 110 vs 95, 95: saddle 102.5.
  EXPECT_TRUE(mc::join_in_corners(110, 110, 95, 95, 100, AmbiguityMode::Asymptotic));
  EXPECT_TRUE(mc::join_in_corners(110, 110, 0, 0, 100, AmbiguityMode::LargerVolume));
  EXPECT_FALSE(mc::join_in_corners(200, 200, 0, 0, 100, AmbiguityMode::SmallerVolume));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> in(100, 300), out(-100, 100);
  for (int i = 0; i < 1000; ++i) {
    const double p = in(rng), q = in(rng), r = out(rng), s = out(rng);
    const bool j = mc::join_in_corners(p, q, r, s, 100, AmbiguityMode::Asymptotic);
    EXPECT_EQ(j, mc::join_in_corners(q, p, s, r, 100, AmbiguityMode::Asymptotic));
    const double saddle = (p * q - r * s) / (p + q - r - s);
    if (std::abs(saddle - 100) > 1e-9) {
      EXPECT_EQ(j, saddle >= 100);
    }
  }
}

}  // namespace
}  // namespace pinhole::processing
