// The dividing-cubes measurer: equal to the cell-by-cell reference on random
// fields and phantoms, objects and borders, streaming, and bad input.

#include "pinhole/processing/dividing_cubes.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/dividing_phantom.hpp"
#include "support/dividing_reference.hpp"

namespace pinhole::processing {
namespace {

using testing::Ellipsoid;
using ::testing::HasSubstr;
using testing::PhantomSpec;

Ellipsoid ball(double x, double y, double z, double r) {
  Ellipsoid e;
  e.center_um = {x, y, z};
  e.semi_axes_um = {r, r, r};
  return e;
}

DividingCubesSettings at(double iso, int levels) {
  DividingCubesSettings s;
  s.iso = iso;
  s.levels = levels;
  return s;
}

void expect_equal_to_reference(const MeasurementResult& r,
                               const std::vector<testing::ReferenceObject>& want,
                               const std::string& what) {
  ASSERT_EQ(r.objects.size(), want.size()) << what;
  for (std::size_t i = 0; i < want.size(); ++i) {
    const ObjectMeasurement& o = r.objects[i];
    const testing::ReferenceObject& w = want[i];
    const std::string where = what + ", object " + std::to_string(i + 1);
    EXPECT_EQ(o.id, int(i) + 1) << where;
    EXPECT_NEAR(o.volume_um3, w.volume, 1e-9 * w.volume) << where;
    EXPECT_NEAR(o.area_um2, w.area, 1e-9 * w.area) << where;
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(o.centroid_um[a], w.moment[a] / w.volume, 1e-9) << where << " axis " << a;
      EXPECT_NEAR(o.bbox_min_um[a], w.lo[a], 1e-12) << where << " axis " << a;
      EXPECT_NEAR(o.bbox_max_um[a], w.hi[a], 1e-12) << where << " axis " << a;
    }
    EXPECT_EQ(o.voxels, w.voxels) << where;
    EXPECT_EQ(o.touches_border, w.border) << where;
    EXPECT_TRUE(o.closed) << where;
  }
}

// Uniformly random samples: every configuration a cube can have, many
// objects, most of them on the border.
TEST(DividingCubes, EqualsTheCellByCellReferenceOnRandomFields) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> value(0, 255);
  int objects = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int width = 7 + trial % 3, height = 6 + trial % 4, depth = 4 + trial % 3;
    std::vector<std::vector<std::uint8_t>> slices(
        depth, std::vector<std::uint8_t>(std::size_t(width) * height));
    for (auto& s : slices) {
      for (auto& x : s) x = std::uint8_t(value(rng));
    }
    std::vector<double> z{0.0};
    for (int k = 1; k < depth; ++k) z.push_back(z.back() + 0.2 + 0.05 * (k % 3));  // non-uniform
    const Grid grid{width, height, depth, 0.19, 0.23};
    std::vector<std::vector<std::uint16_t>> samples;
    for (const auto& s : slices) samples.emplace_back(s.begin(), s.end());
    for (int levels = 0; levels <= 3; ++levels) {
      DividingCubesSettings settings = at(150.5 - trial, levels);
      settings.axial_scale = 1.25;
      DividingCubesMeasurer m(grid, settings);
      for (int k = 0; k < depth; ++k) {
        m.push(k, z[k], SliceView{width, height, 8, slices[k].data(), 0});
      }
      std::vector<double> scaled;
      for (double zk : z) scaled.push_back(zk * 1.25);
      const auto want = testing::dividing_reference(samples, width, height, scaled, 0.19, 0.23,
                                                    settings.iso, levels);
      expect_equal_to_reference(
          m.result(), want, "trial " + std::to_string(trial) + " levels " + std::to_string(levels));
      objects += int(want.size());
    }
  }
  EXPECT_GT(objects, 100);
}

// Levels 6 (64 cells per voxel edge, the most runs and pieces a cube has):
// two cubes side by side in x, in y, in z.
TEST(DividingCubes, EqualsTheCellByCellReferenceAtTheSmallestCube) {
  std::mt19937_64 rng(4);
  std::uniform_int_distribution<int> value(0, 65535);
  for (int trial = 0; trial < 3; ++trial) {
    const int width = trial == 0 ? 3 : 2, height = trial == 1 ? 3 : 2, depth = trial == 2 ? 3 : 2;
    std::vector<std::vector<std::uint16_t>> samples(
        depth, std::vector<std::uint16_t>(std::size_t(width) * height));
    for (auto& s : samples) {
      for (auto& x : s) x = std::uint16_t(value(rng));
    }
    const std::vector<double> z =
        depth == 3 ? std::vector<double>{0.0, 0.26, 0.5} : std::vector<double>{0.0, 0.26};
    DividingCubesMeasurer m(Grid{width, height, depth, 0.2, 0.2}, at(32768.5, 6));
    for (int k = 0; k < depth; ++k)
      m.push(k, z[k], SliceView{width, height, 16, samples[k].data(), 0});
    const auto want = testing::dividing_reference(samples, width, height, z, 0.2, 0.2, 32768.5, 6);
    expect_equal_to_reference(m.result(), want, "trial " + std::to_string(trial));
  }
}

TEST(DividingCubes, EqualsTheCellByCellReferenceOnPhantoms) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    PhantomSpec spec;
    spec.width = 26;
    spec.height = 22;
    spec.depth = 12;
    spec.bits = trial % 2 ? 16 : 8;
    spec.plateau = trial % 2 ? 3000 : 250;
    spec.psf_sigma_xy_um = 0.1;
    spec.psf_sigma_z_um = 0.2;
    Ellipsoid a = ball(1.2, 2.0, 1.4, 1.1);  // cut by the x = 0 border
    Ellipsoid b;
    b.center_um = {3.3, 2.2, 1.5};
    b.semi_axes_um = {0.9, 0.6, 0.7};
    b.rotation = testing::random_rotation(rng);
    const Ellipsoid c = ball(2.4, 3.2, 1.6, 0.45);
    const auto ph = testing::render(spec, {a, b, c});
    const double iso = 0.5 * (spec.background + spec.plateau) + trial;
    for (int levels = 0; levels <= 3; ++levels) {
      const auto want =
          testing::dividing_reference(testing::samples_of(ph), spec.width, spec.height, ph.z_um,
                                      spec.pixel_x_um, spec.pixel_y_um, iso, levels);
      expect_equal_to_reference(
          testing::measure_dividing(ph, at(iso, levels)), want,
          "trial " + std::to_string(trial) + " levels " + std::to_string(levels));
    }
  }
}

TEST(DividingCubes, SeparatesAFieldOfBeadsAndFlagsTheCutOne) {
  PhantomSpec spec;
  spec.width = 80;
  spec.height = 64;
  spec.depth = 26;
  const std::vector<Ellipsoid> beads{ball(2.6, 2.6, 3.0, 1.6), ball(7.4, 2.8, 3.2, 1.4),
                                     ball(3.2, 8.4, 2.8, 1.8), ball(9.0, 8.6, 3.4, 1.5),
                                     ball(15.2, 6.0, 3.2, 1.5)};  // the last crosses x = 79 px
  const auto ph = testing::render(spec, beads);
  const auto r = testing::measure_dividing(ph, at(130, 3));
  ASSERT_EQ(r.objects.size(), beads.size());
  for (std::size_t i = 0; i < beads.size(); ++i) {
    // Objects come in the order of their first cube (z, y, x): find each bead's row.
    const ObjectMeasurement* row = nullptr;
    for (const auto& o : r.objects) {
      if (std::hypot(o.centroid_um[0] - beads[i].center_um[0],
                     o.centroid_um[1] - beads[i].center_um[1]) < 0.5) {
        row = &o;
      }
    }
    ASSERT_NE(row, nullptr) << "bead " << i;
    const bool cut = i == 4;
    EXPECT_EQ(row->touches_border, cut) << "bead " << i;
    if (cut) continue;
    const double r0 = beads[i].semi_axes_um[0];
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(row->centroid_um[a], beads[i].center_um[a], 0.02) << i;
    // Balls of 7 to 9 voxels: the sampled level surface lies 1.2 to 1.7 % inside
    // (marching cubes' too: dividing_cubes_accuracy_test.cpp).
    EXPECT_NEAR(row->volume_um3 / testing::ellipsoid_volume({r0, r0, r0}), 0.985, 0.01)
        << "bead " << i;
    EXPECT_NEAR(row->bbox_min_um[0], beads[i].center_um[0] - r0, 0.15) << "bead " << i;
    EXPECT_NEAR(row->bbox_max_um[2], beads[i].center_um[2] + r0, 0.2) << "bead " << i;
  }
}

TEST(DividingCubes, MinObjectCountsSmallObjects) {
  PhantomSpec spec;
  spec.width = 40;
  spec.height = 30;
  spec.depth = 20;
  const auto ph = testing::render(spec, {ball(2.5, 2.5, 2.5, 1.5), ball(6.0, 3.0, 2.5, 0.5)});
  DividingCubesSettings s = at(130, 2);
  s.min_object_um3 = 2.0;  // between the small ball's 0.52 um3 and the large one's 14
  const auto r = testing::measure_dividing(ph, s);
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_EQ(r.small_objects, 1);
  EXPECT_EQ(r.objects[0].id, 1);
  EXPECT_NEAR(r.objects[0].centroid_um[0], 2.5, 0.05);
}

TEST(DividingCubes, SnapshotsCloseObjectsTheSlabsHavePassed) {
  PhantomSpec spec;
  spec.width = 40;
  spec.height = 30;
  spec.depth = 30;  // z 0 .. 7.6 um
  const auto ph = testing::render(spec, {ball(2.5, 2.5, 1.8, 1.2), ball(5.5, 3.0, 4.0, 2.0)});
  DividingCubesMeasurer m(ph.grid, at(130, 2));
  for (int k = 0; k < 16; ++k) m.push(k, ph.z_um[k], testing::view_of(ph, k));  // to z = 3.9 um
  EXPECT_FALSE(m.complete());
  EXPECT_THROW(m.result(), std::logic_error);
  const auto live = m.snapshot();
  EXPECT_FALSE(live.final);
  EXPECT_EQ(live.slabs_measured, 15);
  EXPECT_EQ(live.slabs_total, 29);
  ASSERT_EQ(live.objects.size(), 2u);
  EXPECT_TRUE(live.objects[0].closed);   // the low ball: ended at z = 3.0 um
  EXPECT_FALSE(live.objects[1].closed);  // the other goes on to 6 um
  for (int k = 16; k < 30; ++k) m.push(k, ph.z_um[k], testing::view_of(ph, k));
  const auto done = m.result();
  EXPECT_TRUE(done.final);
  ASSERT_EQ(done.objects.size(), 2u);
  EXPECT_TRUE(done.objects[1].closed);
  EXPECT_EQ(done.objects[0].volume_um3, live.objects[0].volume_um3);
  EXPECT_GT(done.objects[1].volume_um3, live.objects[1].volume_um3);
  EXPECT_TRUE(done.warnings.empty());
}

TEST(DividingCubes, WarnsWhenTheLevelIsOutsideTheData) {
  PhantomSpec spec;
  spec.width = spec.height = 10;
  spec.depth = 4;
  const auto ph = testing::render(spec, {ball(1, 1, 0.4, 0.5)});
  EXPECT_THAT(testing::measure_dividing(ph, at(300, 0)).warnings.at(0),
              HasSubstr("above the data maximum"));
  const auto all = testing::measure_dividing(ph, at(5, 0));
  EXPECT_THAT(all.warnings.at(0), HasSubstr("at or below the data minimum"));
  ASSERT_EQ(all.objects.size(), 1u);
  EXPECT_TRUE(all.objects[0].touches_border);
}

TEST(DividingCubes, MinCubeFractionsAndLevels) {
  EXPECT_EQ(min_cube_fraction(0), 1.0);
  EXPECT_EQ(min_cube_fraction(4), 0.0625);
  EXPECT_EQ(levels_for_min_cube(1.0), 0);
  EXPECT_EQ(levels_for_min_cube(0.125), 3);
  EXPECT_EQ(levels_for_min_cube(1.0 / 64), 6);
  EXPECT_EQ(levels_for_min_cube(1.0 / 128), std::nullopt);
  EXPECT_EQ(levels_for_min_cube(0.3), std::nullopt);
  EXPECT_EQ(levels_for_min_cube(2.0), std::nullopt);
  EXPECT_THAT(to_string(at(130, 3)), HasSubstr("levels 3 (min cube 1/8 voxel)"));
}

std::string refusal(const Grid& grid, const DividingCubesSettings& s) {
  try {
    DividingCubesMeasurer m(grid, s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(DividingCubes, RefusesBadGridsAndSettings) {
  const Grid good{8, 8, 4, 0.2, 0.2};
  EXPECT_EQ(refusal(good, at(10, 6)), "accepted");
  EXPECT_THAT(refusal({1, 8, 4, 0.2, 0.2}, at(10, 2)), HasSubstr("at least 2 x 2 pixels"));
  EXPECT_THAT(refusal({8, 8, 1, 0.2, 0.2}, at(10, 2)), HasSubstr("depth must be >= 2"));
  EXPECT_THAT(refusal({8, 8, 4, 0.0, 0.2}, at(10, 2)),
              HasSubstr("pixel size must be finite and > 0"));
  EXPECT_THAT(refusal(good, at(NAN, 2)), HasSubstr("iso must be finite"));
  EXPECT_THAT(refusal(good, at(10, 7)), HasSubstr("levels must be 0..6"));
  EXPECT_THAT(refusal(good, at(10, -1)), HasSubstr("(got -1)"));
  DividingCubesSettings s = at(10, 2);
  s.min_object_um3 = -1;
  EXPECT_THAT(refusal(good, s), HasSubstr("min_object_um3 must be >= 0"));
  s = at(10, 2);
  s.axial_scale = 0;
  EXPECT_THAT(refusal(good, s), HasSubstr("axial_scale must be finite and > 0"));
}

TEST(DividingCubes, RefusesBadSlices) {
  const Grid grid{4, 3, 3, 0.2, 0.2};
  std::vector<std::uint8_t> pixels(12, 0);
  std::vector<std::uint16_t> wide(12, 0);
  const SliceView good{4, 3, 8, pixels.data(), 0};
  auto refused = [&](auto&& pushes) {
    DividingCubesMeasurer m(grid, at(10, 1));
    try {
      pushes(m);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(refused([&](auto& m) { m.push(1, 0.0, good); }), HasSubstr("out of z order"));
  EXPECT_THAT(refused([&](auto& m) { m.push(3, 0.0, good); }),
              HasSubstr("outside the grid (0..2)"));
  EXPECT_THAT(refused([&](auto& m) { m.push(0, 0.0, good), m.push(0, 0.0, good); }),
              HasSubstr("pushed twice"));
  EXPECT_THAT(refused([&](auto& m) {
                m.push(0, 0.0, SliceView{3, 3, 8, pixels.data(), 0});
              }),
              HasSubstr("3 x 3 pixels in a 4 x 3 grid"));
  EXPECT_THAT(refused([&](auto& m) {
                m.push(0, 0.0, SliceView{4, 3, 12, pixels.data(), 0});
              }),
              HasSubstr("bits must be 8 or 16"));
  EXPECT_THAT(refused([&](auto& m) {
                m.push(0, 0.0, good), m.push(1, 0.2, SliceView{4, 3, 16, wide.data(), 0});
              }),
              HasSubstr("16-bit data in a 8-bit stack"));
  EXPECT_THAT(refused([&](auto& m) {
                m.push(0, 0.0, SliceView{4, 3, 8, nullptr, 0});
              }),
              HasSubstr("no pixel data"));
  EXPECT_THAT(refused([&](auto& m) {
                m.push(0, 0.0, SliceView{4, 3, 8, pixels.data(), 3});
              }),
              HasSubstr("row stride 3 < row size 4"));
  EXPECT_THAT(refused([&](auto& m) { m.push(0, INFINITY, good); }), HasSubstr("z must be finite"));
  EXPECT_THAT(refused([&](auto& m) { m.push(0, 0.5, good), m.push(1, 0.5, good); }),
              HasSubstr("z must increase with grid index"));
  EXPECT_EQ(
      refused([&](auto& m) { m.push(0, 0.0, good), m.push(1, 0.2, good), m.push(2, 0.4, good); }),
      "accepted");
}

TEST(DividingCubes, ReadsStridedAnd16BitRows) {
  // The same field as 8-bit tightly packed, 8-bit with padded rows and 16-bit.
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int> value(0, 255);
  const int w = 9, h = 8, d = 5;
  std::vector<std::vector<std::uint8_t>> packed(d), padded(d);
  std::vector<std::vector<std::uint16_t>> wide(d);
  for (int k = 0; k < d; ++k) {
    padded[k].assign(std::size_t(12) * h, 0);
    for (int p = 0; p < w * h; ++p) {
      const auto v = std::uint8_t(value(rng));
      packed[k].push_back(v);
      wide[k].push_back(v);
      padded[k][std::size_t(p / w) * 12 + p % w] = v;
    }
  }
  const Grid grid{w, h, d, 0.2, 0.2};
  auto run = [&](auto view_of) {
    DividingCubesMeasurer m(grid, at(140, 2));
    for (int k = 0; k < d; ++k) m.push(k, 0.3 * k, view_of(k));
    return m.result();
  };
  const auto a = run([&](int k) { return SliceView{w, h, 8, packed[k].data(), 0}; });
  const auto b = run([&](int k) { return SliceView{w, h, 8, padded[k].data(), 12}; });
  const auto c = run([&](int k) { return SliceView{w, h, 16, wide[k].data(), 0}; });
  ASSERT_GT(a.objects.size(), 1u);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  ASSERT_EQ(a.objects.size(), c.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].volume_um3, b.objects[i].volume_um3);
    EXPECT_EQ(a.objects[i].area_um2, c.objects[i].area_um2);
  }
}

}  // namespace
}  // namespace pinhole::processing
