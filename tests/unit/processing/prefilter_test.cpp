#include "pinhole/processing/prefilter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

TEST(Prefilter, NamesRoundTrip) {
  for (Prefilter f : {Prefilter::None, Prefilter::Median2D, Prefilter::Median3D, Prefilter::Gaussian3D}) EXPECT_EQ(parse_prefilter(to_string(f)), f);
  EXPECT_FALSE(parse_prefilter("median"));
}

TEST(Prefilter, MedianRemovesSpikesAndKeepsEdges) {
  // 5x4: a step edge at x = 2 and one spike.
  std::vector<std::uint8_t> src = {0, 0, 200, 200, 200,  //
                                   0, 0, 200, 200, 200,  //
                                   0, 255, 200, 200, 200,  //
                                   0, 0, 200, 200, 200};
  std::vector<std::uint8_t> dst(src.size());
  median_3x3(src.data(), dst.data(), 5, 4);
  EXPECT_EQ(dst[2 * 5 + 1], 0);      // spike gone
  EXPECT_EQ(dst[1 * 5 + 3], 200);    // plateau kept
  EXPECT_EQ(dst[0], 0);
  std::vector<std::uint16_t> src16(src.begin(), src.end()), dst16(src.size());
  median_3x3(src16.data(), dst16.data(), 5, 4);
  for (std::size_t i = 0; i < dst.size(); ++i) EXPECT_EQ(dst16[i], dst[i]);
}

// Photon-limited data: raw marching cubes inflates the area; the 2-D median
// removes most of it (the report's observation).
TEST(Prefilter, MedianCutsTheNoiseAreaInflation) {
  const auto ph = testing::photon_limited_ball();
  MeasureSettings s;
  s.iso = 130;
  s.prefilter = Prefilter::None;
  s.min_object_um3 = 1.0;  // noise specks
  const double a = 4 * std::numbers::pi * 9;
  const auto raw = testing::measure(ph, s);
  s.prefilter = Prefilter::Median2D;
  const auto med = testing::measure(ph, s);
  ASSERT_EQ(raw.objects.size(), 1u);
  ASSERT_EQ(med.objects.size(), 1u);
  const double raw_err = raw.objects[0].area_um2 / a - 1, med_err = med.objects[0].area_um2 / a - 1;
  EXPECT_GT(raw_err, 0.10);
  EXPECT_LT(std::abs(med_err), raw_err / 2);
}

}  // namespace
}  // namespace pinhole::processing
