// The streaming 3x3x3 median: spikes gone across slices, edges in place,
// any arrival order, a window's worth of memory.

#include "filters/slice_median_3d.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "support/measure_phantom.hpp"

namespace pinhole::processing {
namespace {

constexpr int kW = 6, kH = 5, kD = 7;

// A half-space (x >= 3) at 200 over 0, plus one spike per slice on the dark side.
std::vector<float> plane(int z) {
  std::vector<float> v(kW * kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) v[y * kW + x] = x >= 3 ? 200.0f : 0.0f;
  }
  v[2 * kW + 1] = 255.0f;                    // a spike that a 2-D median also removes
  if (z % 2) v[(z % kH) * kW + 0] = 255.0f;  // and spikes in alternate slices
  return v;
}

std::vector<std::vector<float>> run(const std::vector<int>& order) {
  filters::SliceMedian3D m(kW, kH, kD);
  std::vector<std::vector<float>> out(kD);
  for (int k : order) {
    for (int j : m.add(k, 0.3 * k, plane(k))) out[j] = m.take(j);
    EXPECT_LE(m.slices_held(), std::size_t(kD));
  }
  return out;
}

TEST(SliceMedian3D, RemovesSpikesAndKeepsTheEdgeInPlace) {
  const auto out = run(testing::in_order(kD));
  for (int z = 0; z < kD; ++z) {
    ASSERT_EQ(out[z].size(), std::size_t(kW * kH)) << z;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        EXPECT_EQ(out[z][y * kW + x], x >= 3 ? 200.0f : 0.0f) << x << "," << y << "," << z;
      }
    }
  }
}

TEST(SliceMedian3D, SameOutputForEveryArrivalOrder) {
  const auto forward = run(testing::in_order(kD));
  std::vector<int> order = testing::in_order(kD);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    std::shuffle(order.begin(), order.end(), rng);
    EXPECT_EQ(run(order), forward);
  }
}

TEST(SliceMedian3D, InOrderHoldsOnlyTheWindow) {
  filters::SliceMedian3D m(kW, kH, kD);
  std::size_t most = 0;
  for (int k = 0; k < kD; ++k) {
    for (int j : m.add(k, k, plane(k))) m.take(j);
    most = std::max(most, m.slices_held());
  }
  EXPECT_LE(most, 3u);
  EXPECT_EQ(m.slices_held(), 0u);
  EXPECT_THROW(m.add(2, 2, plane(2)), std::logic_error);
}

// Photon-limited bead: the 3-D median removes more of raw marching cubes'
// noise-area inflation than the report's 2-D median, for a little volume.
TEST(SliceMedian3D, CutsTheNoiseAreaInflationMoreThanTheTwoDMedian) {
  const auto ph = testing::photon_limited_ball();
  MeasureSettings s;
  s.iso = 130;
  s.min_object_um3 = 1.0;
  const double area = 4 * std::numbers::pi * 9;
  s.prefilter = Prefilter::Median2D;
  const auto m2 = testing::measure(ph, s);
  s.prefilter = Prefilter::Median3D;
  const auto m3 = testing::measure(ph, s);
  ASSERT_EQ(m2.objects.size(), 1u);
  ASSERT_EQ(m3.objects.size(), 1u);
  EXPECT_LT(std::abs(m3.objects[0].area_um2 / area - 1), std::abs(m2.objects[0].area_um2 / area - 1));
  const double volume = 4.0 / 3.0 * std::numbers::pi * 27;
  // A rank filter rounds off curved edges a little: measured here 2-D
  // -2.79 % and 3-D -3.69 % volume (the fixed iso 130 also reads the blurred
  // ball small), area +2.11 % and -0.57 %.
  EXPECT_LT(std::abs(m3.objects[0].volume_um3 - m2.objects[0].volume_um3), 0.015 * volume);
}

}  // namespace
}  // namespace pinhole::processing
