// The streaming 3-D Gaussian: order independence, look-ahead memory, levels.

#include "filters/slice_smoother.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>

namespace pinhole::processing::filters {
namespace {

constexpr int kW = 12, kH = 9, kD = 20;

std::vector<float> slice_values(int k) {
  std::vector<float> v(kW * kH);
  for (int p = 0; p < kW * kH; ++p) v[p] = float((p * 7 + k * 13) % 31);
  return v;
}

std::vector<std::vector<float>> run(const std::vector<int>& order, std::size_t* max_held) {
  SliceSmoother s(kW, kH, kD, 0.2, 0.2, {0.25, 0.25, 0.3});
  std::vector<std::vector<float>> out(kD);
  for (int k : order) {
    for (int j : s.add(k, 0.13 * k, slice_values(k))) out[j] = s.take(j);
    if (max_held) *max_held = std::max(*max_held, s.slices_held());
  }
  return out;
}

TEST(SliceSmoother, SameBitsInAnyArrivalOrder) {
  std::vector<int> order(kD);
  std::iota(order.begin(), order.end(), 0);
  const auto ref = run(order, nullptr);
  for (const auto& v : ref) ASSERT_EQ(v.size(), std::size_t(kW * kH));
  std::mt19937_64 rng(3);
  for (int t = 0; t < 4; ++t) {
    std::shuffle(order.begin(), order.end(), rng);
    const auto other = run(order, nullptr);
    for (int k = 0; k < kD; ++k) {
      ASSERT_EQ(std::memcmp(ref[k].data(), other[k].data(), ref[k].size() * sizeof(float)), 0) << k;
    }
  }
}

TEST(SliceSmoother, InOrderItHoldsOnlyTheLookAhead) {
  std::vector<int> order(kD);
  std::iota(order.begin(), order.end(), 0);
  std::size_t held = 0;
  run(order, &held);
  // 3 sigma_z = 0.9 um = 6.9 slices each side: at most the window plus one.
  EXPECT_LE(held, 15u);
  EXPECT_LT(held, std::size_t(kD));
}

TEST(SliceSmoother, FlatStaysFlatAndVarianceIsTheKernels) {
  SliceSmoother s(kW, kH, 5, 0.2, 0.2, {0.2, 0.2, 0.2});
  std::vector<int> done;
  for (int k = 0; k < 5; ++k) {
    for (int j : s.add(k, 0.2 * k, std::vector<float>(kW * kH, 42.0f))) done.push_back(j);
  }
  ASSERT_EQ(done.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    for (float v : s.take(k)) ASSERT_NEAR(v, 42.0f, 1e-4);
  }
  // A sampled Gaussian of sigma = 1 pixel: variance a little under 1 pixel^2.
  EXPECT_NEAR(s.variance_x_um2(), 0.04, 0.004);
  EXPECT_NEAR(s.variance_z_um2(2), 0.04, 0.004);  // interior slice: full window
  EXPECT_LT(s.variance_z_um2(0), s.variance_z_um2(2));  // one-sided at the end
}

}  // namespace
}  // namespace pinhole::processing::filters
