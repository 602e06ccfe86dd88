#include "pinhole/processing/prefilter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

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

// The median of every pixel's window (clipped at the border, the upper middle
// of an even count), sorted out in full: what median_3x3's min/max network
// must give on any image, 8 or 16 bits, down to 1 x 1.
template <class T>
std::vector<T> sorted_window_medians(const std::vector<T>& src, int w, int h) {
  std::vector<T> out(src.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::vector<T> window;
      for (int yy = y - 1; yy <= y + 1; ++yy) {
        for (int xx = x - 1; xx <= x + 1; ++xx) {
          if (xx >= 0 && xx < w && yy >= 0 && yy < h) window.push_back(src[std::size_t(yy) * w + xx]);
        }
      }
      std::sort(window.begin(), window.end());
      out[std::size_t(y) * w + x] = window[window.size() / 2];
    }
  }
  return out;
}

template <class T>
void expect_medians_on_random_images(std::mt19937& rng, int max_value) {
  std::uniform_int_distribution<int> value(0, max_value), few(0, 3);
  for (int h = 1; h <= 7; ++h) {
    for (int w : {1, 2, 3, 4, 5, 7, 33, 70}) {
      for (int trial = 0; trial < 4; ++trial) {
        std::vector<T> src(std::size_t(w) * h);
        // Ties matter: half the images from a few values only.
        for (T& v : src) v = T(trial % 2 ? value(rng) : few(rng) * (max_value / 3));
        std::vector<T> dst(src.size());
        median_3x3(src.data(), dst.data(), w, h);
        EXPECT_EQ(dst, sorted_window_medians(src, w, h)) << w << " x " << h << ", trial " << trial;
      }
    }
  }
}

TEST(Prefilter, MedianEqualsTheSortedWindowsEverywhere) {
  std::mt19937 rng(33);
  expect_medians_on_random_images<std::uint8_t>(rng, 255);
  expect_medians_on_random_images<std::uint16_t>(rng, 65535);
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
