// The streaming 3-D Gaussian: order independence, look-ahead memory, levels.

#include "filters/slice_smoother.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <stdexcept>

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
  // Ready, but finished only when taken: its z variance is not known before.
  EXPECT_THROW(s.variance_z_um2(0), std::logic_error);
  for (int k = 0; k < 5; ++k) {
    for (float v : s.take(k)) ASSERT_NEAR(v, 42.0f, 1e-4);
  }
  // A sampled Gaussian of sigma = 1 pixel: variance a little under 1 pixel^2.
  EXPECT_NEAR(s.variance_x_um2(), 0.04, 0.004);
  EXPECT_NEAR(s.variance_z_um2(2), 0.04, 0.004);  // interior slice: full window
  EXPECT_LT(s.variance_z_um2(0), s.variance_z_um2(2));  // one-sided at the end
}

// The separable Gaussian in double precision, straight from the definition
// (kernels truncated at 3 sigma and renormalised where cut, z weights from
// the exact positions): what the smoother computes with float sums.
std::vector<std::vector<double>> reference_smoothing(const std::vector<std::vector<float>>& in,
                                                     const std::vector<double>& z, int w, int h,
                                                     double px, std::array<double, 3> sigma) {
  const int d = int(in.size());
  auto blur_1d = [](const std::vector<double>& line, double sigma_px) {
    const int r = int(std::ceil(3 * sigma_px)), n = int(line.size());
    std::vector<double> out(line.size());
    for (int i = 0; i < n; ++i) {
      double sum = 0, wsum = 0;
      for (int j = std::max(-r, -i); j <= std::min(r, n - 1 - i); ++j) {
        const double k = std::exp(-0.5 * j * j / (sigma_px * sigma_px));
        sum += k * line[std::size_t(i + j)];
        wsum += k;
      }
      out[std::size_t(i)] = sum / wsum;
    }
    return out;
  };
  std::vector<std::vector<double>> lateral(in.size(), std::vector<double>(std::size_t(w * h)));
  for (int k = 0; k < d; ++k) {
    std::vector<double> rows(in[k].begin(), in[k].end());
    for (int y = 0; y < h; ++y) {
      std::vector<double> line(rows.begin() + y * w, rows.begin() + (y + 1) * w);
      line = blur_1d(line, sigma[0] / px);
      std::copy(line.begin(), line.end(), rows.begin() + y * w);
    }
    for (int x = 0; x < w; ++x) {
      std::vector<double> line(static_cast<std::size_t>(h));
      for (int y = 0; y < h; ++y) line[std::size_t(y)] = rows[std::size_t(y * w + x)];
      line = blur_1d(line, sigma[1] / px);
      for (int y = 0; y < h; ++y) lateral[k][std::size_t(y * w + x)] = line[std::size_t(y)];
    }
  }
  std::vector<std::vector<double>> out(in.size(), std::vector<double>(std::size_t(w * h), 0.0));
  for (int k = 0; k < d; ++k) {
    double wsum = 0;
    for (int j = 0; j < d; ++j) {
      if (std::abs(z[j] - z[k]) > 3 * sigma[2]) continue;
      const double f = std::exp(-0.5 * (z[j] - z[k]) * (z[j] - z[k]) / (sigma[2] * sigma[2]));
      wsum += f;
      for (std::size_t p = 0; p < out[k].size(); ++p) out[k][p] += f * lateral[j][p];
    }
    for (double& v : out[k]) v /= wsum;
  }
  return out;
}

TEST(SliceSmoother, MatchesTheDoublePrecisionGaussian) {
  // Non-uniform z (a stage's read-back), values up to 310 (clipped 8-bit voxels
  // come back above 255), every arrival order giving the same bits anyway.
  constexpr int w = 40, h = 31, d = 24;
  const std::array<double, 3> sigma{0.25, 0.25, 0.25};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  std::uniform_real_distribution<float> value(0.0f, 310.0f);
  std::vector<double> z(d);
  std::vector<std::vector<float>> in(d, std::vector<float>(std::size_t(w * h)));
  for (int k = 0; k < d; ++k) {
    z[std::size_t(k)] = 0.1311 * k + jitter(rng);
    for (float& v : in[std::size_t(k)]) v = value(rng);
  }
  const auto ref = reference_smoothing(in, z, w, h, 0.1946, sigma);
  std::vector<int> order(d);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  SliceSmoother s(w, h, d, 0.1946, 0.1946, sigma);
  std::vector<std::vector<float>> out(d);
  for (int k : order) {
    for (int j : s.add(k, z[std::size_t(k)], in[std::size_t(k)])) out[std::size_t(j)] = s.take(j);
  }
  // Float sums of a few dozen terms: a few ulps of 310.
  const double tolerance = 1e-4;
  double worst = 0;
  for (int k = 0; k < d; ++k) {
    ASSERT_EQ(out[std::size_t(k)].size(), std::size_t(w * h)) << k;
    for (std::size_t p = 0; p < out[std::size_t(k)].size(); ++p) {
      worst = std::max(worst, std::abs(double(out[std::size_t(k)][p]) - ref[std::size_t(k)][p]));
    }
  }
  EXPECT_LE(worst, tolerance);
}

// The measurer's input: 8-bit samples read in place, a few replaced (the
// clip restoration), and released once no unfinished slice needs them.
TEST(SliceSmoother, ReadsItsInputInPlaceAndReleasesItOnceNoWindowNeedsIt) {
  constexpr int w = 23, h = 17, d = 16;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> value(0, 255);
  std::vector<std::vector<std::uint8_t>> raw(d, std::vector<std::uint8_t>(std::size_t(w * h)));
  std::vector<std::vector<std::pair<std::uint32_t, float>>> replaced(d);
  for (int k = 0; k < d; ++k) {
    for (auto& v : raw[std::size_t(k)]) v = std::uint8_t(value(rng) < 230 ? value(rng) % 200 : 255);
    for (std::size_t p = 0; p < raw[std::size_t(k)].size(); ++p) {
      if (raw[std::size_t(k)][p] == 255) replaced[std::size_t(k)].emplace_back(std::uint32_t(p), 255.0f + float(p % 40));
    }
  }
  const std::array<double, 3> sigma{0.25, 0.25, 0.3};
  auto z = [](int k) { return 0.13 * k; };
  // The same samples as floats, restored, owned by the filter.
  SliceSmoother ref(w, h, d, 0.2, 0.2, sigma);
  std::vector<std::vector<float>> expected(d);
  for (int k = 0; k < d; ++k) {
    std::vector<float> v(raw[std::size_t(k)].begin(), raw[std::size_t(k)].end());
    for (const auto& [at, x] : replaced[std::size_t(k)]) v[at] = x;
    for (int j : ref.add(k, z(k), std::move(v))) expected[std::size_t(j)] = ref.take(j);
  }
  for (bool with_replaced : {false, true}) {
    SliceSmoother s(w, h, d, 0.2, 0.2, sigma);
    std::vector<int> released;
    std::vector<bool> taken(d, false);
    for (int k = 0; k < d; ++k) {
      SliceInput in = SliceInput::view(8, raw[std::size_t(k)].data());
      if (with_replaced) in.replaced = replaced[std::size_t(k)];
      for (int j : s.add(k, z(k), std::move(in))) {
        const std::vector<float> out = s.take(j);
        taken[std::size_t(j)] = true;
        if (with_replaced) {
          for (std::size_t p = 0; p < out.size(); ++p) {
            ASSERT_NEAR(out[p], expected[std::size_t(j)][p], 1e-4) << j;
          }
        }
      }
      for (int r : s.take_released()) {
        // Released only once every slice within 3 sigma_z of it is finished.
        for (int j = 0; j < d; ++j) {
          if (std::abs(z(j) - z(r)) <= 0.9) {
            EXPECT_TRUE(taken[std::size_t(j)]) << r << " before " << j;
          }
        }
        released.push_back(r);
      }
      EXPECT_LE(s.slices_held(), 15u);
    }
    std::sort(released.begin(), released.end());
    std::vector<int> all(d);
    std::iota(all.begin(), all.end(), 0);
    EXPECT_EQ(released, all);
    EXPECT_EQ(s.slices_held(), 0u);
  }
}

TEST(SliceSmoother, EightBitSamplesInPlaceGiveTheBitsOfTheirFloats) {
  SliceSmoother a(kW, kH, kD, 0.2, 0.2, {0.25, 0.25, 0.3}), b(kW, kH, kD, 0.2, 0.2, {0.25, 0.25, 0.3});
  std::vector<std::vector<std::uint8_t>> raw(kD);
  for (int k = 0; k < kD; ++k) {
    const std::vector<float> v = slice_values(k);
    raw[std::size_t(k)].assign(v.begin(), v.end());
    std::vector<int> ra = a.add(k, 0.13 * k, v), rb = b.add(k, 0.13 * k, SliceInput::view(8, raw[std::size_t(k)].data()));
    ASSERT_EQ(ra, rb);
    for (int j : ra) {
      const std::vector<float> x = a.take(j), y = b.take(j);
      ASSERT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(float)), 0) << j;
    }
  }
}

// Replaced samples given with the input, or their differences added after
// take() (as the measurer does when it learns them only with the level): the
// same bits, whichever slices share a pixel's replacement.
TEST(SliceSmoother, DeltasAddedAfterTakingGiveTheBitsOfReplacedSamples) {
  constexpr int w = 19, h = 13, d = 12;
  std::mt19937 rng(7);
  std::vector<std::vector<std::uint8_t>> raw(d, std::vector<std::uint8_t>(std::size_t(w * h)));
  std::vector<SliceSmoother::Deltas> deltas(d);
  std::vector<std::vector<std::pair<std::uint32_t, float>>> replaced(d);
  for (int k = 0; k < d; ++k) {
    for (std::size_t p = 0; p < raw[std::size_t(k)].size(); ++p) {
      // Clipped in a block that spans slices, so windows share pixels.
      const bool top = (p % w) < 6 && p / w < 5 && k > 2 && k < 9 ? rng() % 2 == 0 : rng() % 50 == 0;
      raw[std::size_t(k)][p] = top ? 255 : std::uint8_t(rng() % 200);
      if (top) {
        const float value = 255.0f + float(rng() % 400) / 7.0f;
        replaced[std::size_t(k)].emplace_back(std::uint32_t(p), value);
        deltas[std::size_t(k)].emplace_back(std::uint32_t(p), value - 255.0f);
      }
    }
  }
  SliceSmoother given(w, h, d, 0.2, 0.2, {0.3, 0.3, 0.4}), later(w, h, d, 0.2, 0.2, {0.3, 0.3, 0.4});
  int compared = 0;
  for (int k = 0; k < d; ++k) {
    SliceInput in = SliceInput::view(8, raw[std::size_t(k)].data());
    in.replaced = replaced[std::size_t(k)];
    const std::vector<int> ready = given.add(k, 0.21 * k, std::move(in));
    ASSERT_EQ(ready, later.add(k, 0.21 * k, SliceInput::view(8, raw[std::size_t(k)].data())));
    for (int j : ready) {
      const std::vector<float> x = given.take(j);
      std::vector<float> y = later.take(j);
      if (j + 6 < d) {
        EXPECT_THROW(later.add_blurred_deltas(j + 6, [&](int i) { return &deltas[std::size_t(i)]; }, y.data()),
                     std::logic_error);  // not taken yet
      }
      later.add_blurred_deltas(j, [&](int i) { return &deltas[std::size_t(i)]; }, y.data());
      ASSERT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(float)), 0) << j;
      ++compared;
    }
  }
  EXPECT_EQ(compared, d);
}

}  // namespace
}  // namespace pinhole::processing::filters
