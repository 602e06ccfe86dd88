#include "pinhole/processing/estimate_iso.hpp"

#include <gtest/gtest.h>

#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

std::vector<SliceView> views(const testing::Phantom& ph) {
  std::vector<SliceView> v;
  for (int k = 0; k < ph.grid.depth; ++k) v.push_back(testing::view_of(ph, k));
  return v;
}

testing::Ellipsoid ball(double r) {
  testing::Ellipsoid e;
  e.center_um = {4, 4, 4};
  e.semi_axes_um = {r, r, r};
  return e;
}

TEST(EstimateIso, HalfWayBetweenBackgroundAndPlateau) {
  testing::PhantomSpec spec;
  spec.width = spec.height = 44;
  spec.depth = 32;
  spec.psf_sigma_xy_um = 0.1;
  spec.psf_sigma_z_um = 0.3;
  const auto ph = testing::render(spec, {ball(2.5)});
  const IsoEstimate e = estimate_iso(views(ph));
  EXPECT_TRUE(e.valid);
  EXPECT_DOUBLE_EQ(e.background, 10);
  EXPECT_DOUBLE_EQ(e.plateau, 250);
  EXPECT_DOUBLE_EQ(e.iso, 130);
}

// Noisy interiors near the top of the range clip at 255: a median of the deep
// interior still finds the plateau, a mean would not.
TEST(EstimateIso, ClippingDoesNotBiasThePlateau) {
  testing::PhantomSpec spec;
  spec.width = spec.height = 44;
  spec.depth = 32;
  spec.plateau = 240;
  spec.photons_at_plateau = 60;  // sd ~ 31 grey levels: a good part clips
  const auto ph = testing::render(spec, {ball(2.8)});
  const IsoEstimate e = estimate_iso(views(ph));
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.plateau, 240, 6);
  EXPECT_NEAR(e.background, 10, 3);
  // The mean of the same interior reads low.
  double sum = 0;
  int n = 0;
  for (int k = 0; k < ph.grid.depth; ++k)
    for (int y = 0; y < 44; ++y)
      for (int x = 0; x < 44; ++x) {
        if (ball(2.0).normalized_radius({x * 0.1946, y * 0.1946, k * 0.2622}) < 1) {
          sum += ph.slices8[k][y * 44 + x];
          ++n;
        }
      }
  EXPECT_LT(sum / n, 240 - 3);
  EXPECT_GT(std::abs(sum / n - 240), std::abs(e.plateau - 240));
}

TEST(EstimateIso, ConstantDataIsInvalid) {
  testing::PhantomSpec spec;
  spec.width = spec.height = 8;
  spec.depth = 3;
  const auto ph = testing::render(spec, {});
  const IsoEstimate e = estimate_iso(views(ph));
  EXPECT_FALSE(e.valid);
  EXPECT_FALSE(e.note.empty());
}

TEST(EstimateIso, RejectsMixedSlices) {
  std::vector<std::uint8_t> a(16), b(9);
  std::vector<SliceView> v{{4, 4, 8, a.data(), 0}, {3, 3, 8, b.data(), 0}};
  EXPECT_THROW(estimate_iso(v), std::invalid_argument);
}

}  // namespace
}  // namespace pinhole::processing
