// Ellipse fitting per direction against the exact sections of voxelised
// ellipsoids (a voxel is in when its centre is), many sizes, orientations and
// voxel shapes; and the objects of a thresholded stack.
#include "segmentation/ellipse_fit_sections.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "segmentation/thresholded_objects.hpp"
#include "support/ellipsoid_sections.hpp"

namespace pinhole::processing::segmentation {
namespace {

using testing::Ellipsoid;

// The ellipsoid's voxels (centre inside) in a box with one empty voxel all round.
ObjectBox voxelise(const Ellipsoid& e, const std::array<double, 3>& voxel) {
  ObjectBox box;
  for (int a = 0; a < 3; ++a) {
    const double reach = std::max({e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2]});
    box.size[std::size_t(a)] =
        int(std::ceil((e.center_um[std::size_t(a)] + reach) / voxel[std::size_t(a)])) + 2;
  }
  box.in.assign(std::size_t(box.size[0]) * box.size[1] * box.size[2], 0);
  std::size_t at = 0;
  for (int k = 0; k < box.size[2]; ++k) {
    for (int j = 0; j < box.size[1]; ++j) {
      for (int i = 0; i < box.size[0]; ++i, ++at) {
        if (e.normalized_radius({i * voxel[0], j * voxel[1], k * voxel[2]}) < 1) box.in[at] = 255;
      }
    }
  }
  return box;
}

TEST(EllipseFitSections, FitsTheExactSectionsOfVoxelisedEllipsoids) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> axis(1.5, 4.5);
  const std::array<std::array<double, 3>, 3> voxels = {
      {{0.1946, 0.1946, 0.2622}, {0.2, 0.2, 0.2}, {0.15, 0.2, 0.5}}};
  double sum_area_error = 0, worst_area_error = 0, sum_centre_error = 0;
  int sections = 0, fitted = 0;
  for (int trial = 0; trial < 18; ++trial) {
    const auto& voxel = voxels[std::size_t(trial % 3)];
    Ellipsoid e;
    e.semi_axes_um = {axis(rng), axis(rng), axis(rng)};
    const double reach = std::max({e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2]}) + 1;
    e.center_um = {reach + 0.37 * voxel[0], reach + 0.61 * voxel[1], reach + 0.23 * voxel[2]};
    e.rotation = testing::random_rotation(rng);
    const ObjectBox box = voxelise(e, voxel);
    for (Axis a : {Axis::X, Axis::Y, Axis::Z}) {
      SectionFitCounts counts;
      const auto family = fit_sections(box, a, voxel, &counts);
      fitted += counts.fitted;
      const auto [u, v] = plane_axes(a);
      for (int p = 0; p < int(family.size()); ++p) {
        const auto exact = testing::exact_section(e, a, p * voxel[std::size_t(int(a))]);
        if (!family[std::size_t(p)]) {
          // No voxel centre inside: the plane misses the ellipsoid or grazes it.
          if (exact) {
            EXPECT_LT(exact->area_um2(), 4 * voxel[std::size_t(u)] * voxel[std::size_t(v)]);
          }
          continue;
        }
        ASSERT_TRUE(exact.has_value()) << "a section where the ellipsoid is not";
        // Judged where the section is at least 8 pixels across its narrow way.
        const double narrow = std::sqrt(std::min(exact->suu, exact->svv));
        if (2 * narrow < 8 * std::max(voxel[std::size_t(u)], voxel[std::size_t(v)])) continue;
        const double error = family[std::size_t(p)]->area_um2() / exact->area_um2() - 1;
        sum_area_error += std::abs(error);
        worst_area_error = std::max(worst_area_error, std::abs(error));
        sum_centre_error += std::hypot(family[std::size_t(p)]->cu - exact->cu,
                                       family[std::size_t(p)]->cv - exact->cv);
        ++sections;
      }
    }
  }
  ASSERT_GT(sections, 1000);
  std::printf(
      "sections %d (fitted %d): area error mean %.3f %%, worst %.3f %%; centre error mean %.4f "
      "um\n",
      sections, fitted, 100 * sum_area_error / sections, 100 * worst_area_error,
      sum_centre_error / sections);
  EXPECT_LT(sum_area_error / sections, 0.015);
  EXPECT_LT(worst_area_error, 0.08);
  EXPECT_LT(sum_centre_error / sections, 0.03);
}

TEST(EllipseFitSections, TinySectionsGetTheirMomentEllipse) {
  ObjectBox box;
  box.size = {5, 5, 3};
  box.in.assign(75, 0);
  box.in[(1 * 5 + 2) * 5 + 2] = 255;  // one voxel, (2, 2, 1)
  SectionFitCounts counts;
  const auto family = fit_sections(box, Axis::Z, {0.2, 0.2, 0.5}, &counts);
  ASSERT_TRUE(family[1].has_value());
  EXPECT_FALSE(family[0].has_value());
  EXPECT_EQ(counts.fitted, 0);
  EXPECT_EQ(counts.moments, 1);
  // A pixel's square: centre at its centre, area pi/3 of the square's.
  EXPECT_NEAR(family[1]->cu, 0.4, 1e-12);
  EXPECT_NEAR(family[1]->cv, 0.4, 1e-12);
  EXPECT_NEAR(family[1]->area_um2(), std::numbers::pi / 3 * 0.04, 1e-12);
}

TEST(ThresholdedStack, FindsFaceConnectedObjectsInVoxelOrder) {
  // Slice 0: a 2x2 block at (1..2, 1..2); slice 1: a voxel touching it only
  // along an edge (diagonally), and one on its face; slice 2: a far voxel.
  const int w = 6, h = 5;
  std::vector<std::vector<std::uint8_t>> slices(3,
                                                std::vector<std::uint8_t>(std::size_t(w) * h, 0));
  for (int y = 1; y <= 2; ++y) {
    for (int x = 1; x <= 2; ++x) slices[0][std::size_t(y) * w + x] = 200;
  }
  slices[1][std::size_t(3) * w + 3] = 200;  // edge-neighbour of (2, 2, 0): its own object
  slices[1][std::size_t(1) * w + 1] = 200;  // on the block's face
  slices[2][std::size_t(4) * w + 5] = 120;  // below the iso
  slices[2][std::size_t(0) * w + 5] = 150;
  ThresholdedStack stack(w, h, 3, 150);
  for (int z : {2, 0, 1}) stack.add(z, SliceView{w, h, 8, slices[std::size_t(z)].data(), 0});
  const auto objects = stack.objects();
  ASSERT_EQ(objects.size(), 3u);
  EXPECT_EQ(objects[0].voxels, 5u);
  EXPECT_EQ(objects[0].lo, (std::array<int, 3>{1, 1, 0}));
  EXPECT_EQ(objects[0].hi, (std::array<int, 3>{2, 2, 1}));
  EXPECT_EQ(objects[1].lo, (std::array<int, 3>{3, 3, 1}));
  EXPECT_EQ(objects[2].lo, (std::array<int, 3>{5, 0, 2}));  // 150 >= iso 150: in
  const ObjectBox box = object_box(objects[0], 1);
  EXPECT_EQ(box.origin, (std::array<int, 3>{0, 0, -1}));
  EXPECT_EQ(box.size, (std::array<int, 3>{4, 4, 4}));
  EXPECT_EQ(box.at(1, 1, 2), 255);  // (1, 1, 1) in the stack
  EXPECT_EQ(box.at(2, 1, 2), 0);
}

TEST(ThresholdedStack, RefusesBadSlices) {
  std::vector<std::uint8_t> pixels(12);
  ThresholdedStack stack(4, 3, 2, 10);
  EXPECT_THROW(stack.add(2, SliceView{4, 3, 8, pixels.data(), 0}), std::invalid_argument);
  EXPECT_THROW(stack.add(0, SliceView{3, 4, 8, pixels.data(), 0}), std::invalid_argument);
  stack.add(0, SliceView{4, 3, 8, pixels.data(), 0});
  EXPECT_THROW(stack.add(0, SliceView{4, 3, 8, pixels.data(), 0}), std::invalid_argument);
  EXPECT_THROW(stack.add(1, SliceView{4, 3, 16, pixels.data(), 0}), std::invalid_argument);
  EXPECT_THROW(stack.objects(), std::logic_error);
}

}  // namespace
}  // namespace pinhole::processing::segmentation
