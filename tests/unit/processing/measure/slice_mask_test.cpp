#include "measure/slice_mask.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace pinhole::processing {
namespace {

// Every bit equals the rule of the rest of the measurer, double(v) >= iso,
// the ring is out, the spare bits beyond the row are clear, and the range
// asked for is the samples' smallest and largest: for each
// sample type, widths around the 16-pixel SIMD blocks and the 64-bit words,
// and levels below, inside and above the type's range; each row's span is
// its words with in-bits and rows_in() its rows with any, also in a mask
// reused from another level.
template <class T>
void check_classification(mc::SliceSamples::Type type, double max_value, std::mt19937& rng) {
  for (int trial = 0; trial < 80; ++trial) {
    const int w = 1 + int(rng() % 200), h = 1 + int(rng() % 8);
    std::vector<T> v(std::size_t(w) * h);
    for (T& x : v) x = T(std::floor(std::uniform_real_distribution<double>(0, max_value + 1)(rng)));
    if constexpr (std::is_floating_point_v<T>) {
      for (T& x : v) x += T(std::uniform_real_distribution<double>(0, 1)(rng));
    }
    if (trial % 2) {  // rows of 0, at the ends too (rows_in() ends inside the slice)
      for (int y = 0; y < h; ++y) {
        if (rng() % 3 == 0) std::fill_n(v.begin() + std::ptrdiff_t(y) * w, w, T(0));
      }
    }
    const double levels[] = {-3.0, 0.0, 0.5, double(v[0]), double(v[0]) + 1e-9, max_value / 2 + 0.25,
                             max_value, max_value + 1, 1e12};
    const double iso = levels[trial % 9];
    mc::SliceSamples s;
    s.data = v.data();
    s.type = type;
    s.width = w;
    s.height = h;
    mc::SliceMask mask;
    std::pair<unsigned, unsigned> range{0, 0};
    const bool integer = !std::is_floating_point_v<T>;
    mask.classify(s, iso, integer ? &range : nullptr);
    if (integer) {
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      EXPECT_EQ(range.first, unsigned(*lo)) << "width " << w;
      EXPECT_EQ(range.second, unsigned(*hi)) << "width " << w;
    }
    bool any = false;
    for (int y = 0; y < h + 2; ++y) {
      for (int x = 0; x < mask.words_per_row() * 64; ++x) {
        const bool real = x >= 1 && y >= 1 && x <= w && y <= h;
        const bool expected = real && double(v[std::size_t(y - 1) * w + (x - 1)]) >= iso;
        ASSERT_EQ(bool((mask.row(y)[x >> 6] >> (x & 63)) & 1), expected)
            << "width " << w << " iso " << iso << " at " << x << "," << y;
        any = any || expected;
      }
    }
    EXPECT_EQ(mask.any(), any);
    // Each row's span is exactly its words with in-bits, and rows_in() the rows with any.
    int first_row = 0, end_row = 0;
    for (int y = 0; y < h + 2; ++y) {
      if (!mask.span(y).empty()) first_row = end_row == 0 ? y : first_row, end_row = y + 1;
    }
    EXPECT_EQ(mask.rows_in().empty(), end_row == 0) << "width " << w;
    if (end_row) {
      EXPECT_TRUE(mask.rows_in().first == first_row && mask.rows_in().end == end_row)
          << "width " << w;
    }
    for (int y = 0; y < h + 2; ++y) {
      int first = 0, end = 0;
      for (int k = 0; k < mask.words_per_row(); ++k) {
        if (mask.row(y)[k]) first = end == 0 ? k : first, end = k + 1;
      }
      const mc::SliceMask::Span span = mask.span(y);
      EXPECT_EQ(span.empty(), end == 0) << "width " << w << " row " << y;
      if (end) {
        EXPECT_TRUE(span.first == first && span.end == end) << "width " << w << " row " << y;
      }
    }
    // A mask of the same shape, classified before at another level, is
    // rewritten to the same bits and spans (classify() clears nothing first).
    mc::SliceMask reused;
    reused.classify(s, levels[(trial + 4) % 9]);
    reused.classify(s, iso);
    EXPECT_EQ(reused.any(), mask.any());
    EXPECT_EQ(reused.rows_in().empty(), mask.rows_in().empty());
    if (mask.any()) {
      EXPECT_TRUE(reused.rows_in().first == mask.rows_in().first &&
                  reused.rows_in().end == mask.rows_in().end);
    }
    for (int y = 0; y < h + 2; ++y) {
      for (int k = 0; k < mask.words_per_row(); ++k) ASSERT_EQ(reused.row(y)[k], mask.row(y)[k]);
      EXPECT_EQ(reused.span(y).empty(), mask.span(y).empty());
      if (!mask.span(y).empty()) {
        EXPECT_TRUE(reused.span(y).first == mask.span(y).first &&
                    reused.span(y).end == mask.span(y).end);
      }
    }
  }
}

TEST(SliceMask, BitsFollowValueAtLeastIsoForEveryType) {
  std::mt19937 rng(3);
  check_classification<std::uint8_t>(mc::SliceSamples::Type::U8, 255, rng);
  check_classification<std::uint16_t>(mc::SliceSamples::Type::U16, 65535, rng);
  check_classification<float>(mc::SliceSamples::Type::F32, 1000, rng);
}

TEST(SliceMask, FloatSamplesAgainstALevelBetweenTwoFloats) {
  // iso sits between two adjacent floats: the upper one is in, the lower out.
  const float below = 100.0f, above = std::nextafter(below, 200.0f);
  std::vector<float> v{below, above};
  mc::SliceSamples s;
  s.data = v.data();
  s.type = mc::SliceSamples::Type::F32;
  s.width = 2;
  s.height = 1;
  mc::SliceMask mask;
  mask.classify(s, 0.5 * (double(below) + double(above)));
  EXPECT_FALSE(mask.in(1, 1));
  EXPECT_TRUE(mask.in(2, 1));
}

}  // namespace
}  // namespace pinhole::processing
