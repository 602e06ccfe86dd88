// The local operators against hand-worked windows and against a brute-force
// reference with the edge pixels repeated outwards (BORDER_REPLICATE, the
// border local_operator.hpp documents and why), on 8- and 16-bit slices.
#include "pinhole/processing/local_operator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace pinhole::processing {
namespace {

template <class T>
std::vector<T> apply(const LocalOperator& op, const std::vector<T>& image, int w, int h) {
  std::vector<T> out(image.size());
  apply_local_operator(op, SliceView{w, h, int(sizeof(T) * 8), image.data(), 0}, out.data());
  return out;
}

// The k x k window at (x, y), coordinates clamped into the image.
template <class T>
std::vector<T> window(const std::vector<T>& image, int w, int h, int x, int y, int k) {
  std::vector<T> values;
  for (int dy = -k / 2; dy <= k / 2; ++dy) {
    for (int dx = -k / 2; dx <= k / 2; ++dx) {
      values.push_back(
          image[std::size_t(std::clamp(y + dy, 0, h - 1)) * w + std::clamp(x + dx, 0, w - 1)]);
    }
  }
  return values;
}

enum class Rank { Mean, Median, Max, Min };

template <class T>
std::vector<T> reference(Rank rank, const std::vector<T>& image, int w, int h, int k) {
  std::vector<T> out(image.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::vector<T> v = window(image, w, h, x, y, k);
      std::sort(v.begin(), v.end());
      std::uint64_t sum = 0;
      for (T t : v) sum += t;
      const std::uint64_t n = v.size();
      T r = 0;
      switch (rank) {
        case Rank::Mean:
          r = T((2 * sum + n) / (2 * n));
          break;  // nearest (no ties: n is odd)
        case Rank::Median:
          r = v[n / 2];
          break;
        case Rank::Max:
          r = v.back();
          break;
        case Rank::Min:
          r = v.front();
          break;
      }
      out[std::size_t(y) * w + x] = r;
    }
  }
  return out;
}

template <class T>
std::vector<T> reference(LocalOperatorKind kind, const std::vector<T>& image, int w, int h, int k) {
  switch (kind) {
    case LocalOperatorKind::Mean:
      return reference(Rank::Mean, image, w, h, k);
    case LocalOperatorKind::Median:
      return reference(Rank::Median, image, w, h, k);
    case LocalOperatorKind::Maximum:
      return reference(Rank::Max, image, w, h, k);
    case LocalOperatorKind::Minimum:
      return reference(Rank::Min, image, w, h, k);
    case LocalOperatorKind::Opening:
      return reference(Rank::Max, reference(Rank::Min, image, w, h, k), w, h, k);
    case LocalOperatorKind::Closing:
      return reference(Rank::Min, reference(Rank::Max, image, w, h, k), w, h, k);
  }
  return {};
}

constexpr LocalOperatorKind kAll[] = {LocalOperatorKind::Mean,    LocalOperatorKind::Median,
                                      LocalOperatorKind::Maximum, LocalOperatorKind::Minimum,
                                      LocalOperatorKind::Opening, LocalOperatorKind::Closing};

// clang-format off
// A dark field with a one-pixel spike (200) and a bright corner region (100).
const std::vector<std::uint8_t> kScene = {
    0,   0,   0,   0,   0,
    0,   0, 200,   0,   0,
    0,   0,   0, 100, 100,
    0,   0, 100, 100, 100,
    0, 100, 100, 100, 100};

TEST(LocalOperator, HandWorkedThreeByThree) {
  // median: the spike's window holds one 200 and eight 0: gone; the corner's
  // staircase edge stays where it is.
  EXPECT_EQ(apply({LocalOperatorKind::Median, 3}, kScene, 5, 5), (std::vector<std::uint8_t>{
    0,   0,   0,   0,   0,
    0,   0,   0,   0,   0,
    0,   0,   0, 100, 100,
    0,   0, 100, 100, 100,
    0, 100, 100, 100, 100}));
  // maximum: the spike grows to 3x3; pixel (0,0)'s window (0..1, 0..1) misses it.
  EXPECT_EQ(apply({LocalOperatorKind::Maximum, 3}, kScene, 5, 5), (std::vector<std::uint8_t>{
      0, 200, 200, 200,   0,
      0, 200, 200, 200, 100,
      0, 200, 200, 200, 100,
    100, 100, 100, 100, 100,
    100, 100, 100, 100, 100}));
  // minimum: only windows wholly in the corner region keep 100; at the
  // bottom-right the repeated edge pixels are 100 too, so it is not eaten.
  EXPECT_EQ(apply({LocalOperatorKind::Minimum, 3}, kScene, 5, 5), (std::vector<std::uint8_t>{
    0,   0,   0,   0,   0,
    0,   0,   0,   0,   0,
    0,   0,   0,   0,   0,
    0,   0,   0,   0, 100,
    0,   0,   0, 100, 100}));
  // opening: the spike is gone; the corner comes back where a 3x3 square fits
  // in it, which pixel (1,4)'s lone 100 at the staircase does not.
  EXPECT_EQ(apply({LocalOperatorKind::Opening, 3}, kScene, 5, 5), (std::vector<std::uint8_t>{
    0,   0,   0,   0,   0,
    0,   0,   0,   0,   0,
    0,   0,   0, 100, 100,
    0,   0, 100, 100, 100,
    0,   0, 100, 100, 100}));
  // closing: the spike's dilated square touches the top edge, whose repeated
  // row keeps column 2 at 200 after the erosion; dark notches of the corner fill.
  EXPECT_EQ(apply({LocalOperatorKind::Closing, 3}, kScene, 5, 5), (std::vector<std::uint8_t>{
      0,   0, 200,   0,   0,
      0,   0, 200,   0,   0,
      0,   0, 100, 100, 100,
      0,   0, 100, 100, 100,
    100, 100, 100, 100, 100}));
  // mean, rounded: pixel (2,2) sees 200 + 100 * 3 = 500 / 9 = 55.6 -> 56;
  // pixel (4,0)'s window is rows 0,0,1 x columns 3,4,4, all 0.
  EXPECT_EQ(apply({LocalOperatorKind::Mean, 3}, kScene, 5, 5), (std::vector<std::uint8_t>{
     0, 22, 22, 22,   0,
     0, 22, 33, 44,  33,
     0, 33, 56, 78,  67,
    11, 33, 67, 89, 100,
    22, 56, 89, 100, 100}));
}
// clang-format on

// The report's images have objects cut by the field's edge: with the edge
// repeated outwards, an erosion and an opening leave a region that fills
// the image's edge as it is, as a constant background border would not.
TEST(LocalOperator, BorderIsRepeatedNotBackground) {
  const int w = 6, h = 4;
  std::vector<std::uint8_t> image(std::size_t(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 3; x < w; ++x) image[std::size_t(y) * w + x] = 180;  // the right half, to the edge
  }
  for (LocalOperatorKind kind : {LocalOperatorKind::Minimum, LocalOperatorKind::Opening}) {
    const auto out = apply({kind, 3}, image, w, h);
    for (int y = 0; y < h; ++y) {
      EXPECT_EQ(out[std::size_t(y) * w + w - 1], 180) << to_string(kind) << " row " << y;
      EXPECT_EQ(out[std::size_t(y) * w + 4], 180) << to_string(kind) << " row " << y;
      // The region's inner edge: eroded by one column, and restored by the opening.
      EXPECT_EQ(out[std::size_t(y) * w + 3], kind == LocalOperatorKind::Opening ? 180 : 0)
          << to_string(kind);
    }
  }
  // The median of a corner pixel counts the repeated corner four times: a
  // bright corner pixel among dark neighbours survives a 3x3 median.
  std::vector<std::uint8_t> corner(16, 10);
  corner[0] = 250;
  EXPECT_EQ(apply({LocalOperatorKind::Median, 3}, corner, 4, 4)[0], 10);  // 4 x 250, 5 x 10
  corner[1] = corner[4] = 250;  // now 6 of the 9 repeated values
  EXPECT_EQ(apply({LocalOperatorKind::Median, 3}, corner, 4, 4)[0], 250);
}

template <class T>
void expect_reference(std::mt19937_64& rng, int max_value) {
  std::uniform_int_distribution<int> value(0, max_value), dim(1, 23);
  for (int trial = 0; trial < 12; ++trial) {
    const int w = dim(rng), h = dim(rng);
    std::vector<T> image(std::size_t(w) * h);
    for (T& v : image) v = T(value(rng));
    for (LocalOperatorKind kind : kAll) {
      for (int k : {3, 5, 7, 9}) {
        EXPECT_EQ(apply<T>({kind, k}, image, w, h), reference(kind, image, w, h, k))
            << to_string({kind, k}) << " on " << w << "x" << h << ", " << sizeof(T) * 8 << " bit";
      }
    }
  }
}

TEST(LocalOperator, MatchesBruteForceOnRandomSlices8Bit) {
  std::mt19937_64 rng(7);
  expect_reference<std::uint8_t>(rng, 255);
}

TEST(LocalOperator, MatchesBruteForceOnRandomSlices16Bit) {
  std::mt19937_64 rng(8);
  expect_reference<std::uint16_t>(rng, 65535);  // sizes 7 and 9: the wide 16-bit median
}

TEST(LocalOperator, SixteenBitWideMedianEqualsEightBitOnSmallValues) {
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int> value(0, 255);
  const int w = 37, h = 29;
  std::vector<std::uint8_t> eight(std::size_t(w) * h);
  for (auto& v : eight) v = std::uint8_t(value(rng));
  const std::vector<std::uint16_t> sixteen(eight.begin(), eight.end());
  for (int k : {7, 11, 15}) {
    const auto a = apply<std::uint8_t>({LocalOperatorKind::Median, k}, eight, w, h);
    const auto b = apply<std::uint16_t>({LocalOperatorKind::Median, k}, sixteen, w, h);
    EXPECT_EQ(std::vector<std::uint16_t>(a.begin(), a.end()), b) << "size " << k;
  }
}

TEST(LocalOperator, ReadsRowsWithAStride) {
  const int w = 5, h = 5, stride = 8;
  std::vector<std::uint8_t> padded(std::size_t(stride) * h, 77);
  for (int y = 0; y < h; ++y) std::copy_n(kScene.begin() + y * w, w, padded.begin() + y * stride);
  for (LocalOperatorKind kind : kAll) {
    std::vector<std::uint8_t> out(std::size_t(w) * h);
    apply_local_operator({kind, 3}, SliceView{w, h, 8, padded.data(), std::size_t(stride)},
                         out.data());
    EXPECT_EQ(out, apply({kind, 3}, kScene, w, h)) << to_string(kind);
  }
}

TEST(LocalOperator, ParsesNamesAndSizes) {
  EXPECT_EQ(parse_local_operator("median"), (LocalOperator{LocalOperatorKind::Median, 3}));
  EXPECT_EQ(parse_local_operator("mean:5"), (LocalOperator{LocalOperatorKind::Mean, 5}));
  EXPECT_EQ(parse_local_operator("dilation:7"), (LocalOperator{LocalOperatorKind::Maximum, 7}));
  EXPECT_EQ(parse_local_operator("erosion"), (LocalOperator{LocalOperatorKind::Minimum, 3}));
  EXPECT_EQ(parse_local_operator("closing:15"), (LocalOperator{LocalOperatorKind::Closing, 15}));
  for (LocalOperatorKind kind : kAll) {
    const LocalOperator op{kind, 9};
    EXPECT_EQ(parse_local_operator(to_string(op)), op) << to_string(op);
  }
}

TEST(LocalOperator, RefusesBadTextWithAClearMessage) {
  auto message = [](const char* text) {
    try {
      parse_local_operator(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("median:4").find("odd number from 3 to 15"), std::string::npos)
      << message("median:4");
  EXPECT_NE(message("median:1").find("odd number"), std::string::npos);
  EXPECT_NE(message("median:17").find("odd number"), std::string::npos);
  EXPECT_NE(message("median:").find("odd number"), std::string::npos);
  EXPECT_NE(message("median:3x").find("odd number"), std::string::npos);
  EXPECT_NE(message("blur:3").find("unknown local operator 'blur'"), std::string::npos)
      << message("blur:3");
  EXPECT_NE(message("").find("unknown local operator"), std::string::npos);
  EXPECT_NE(message("Median").find("known: mean, median"), std::string::npos);
}

TEST(LocalOperator, RefusesUnusableSlices) {
  std::vector<std::uint8_t> pixels(16), out(16);
  EXPECT_THROW(apply_local_operator({}, SliceView{4, 4, 12, pixels.data(), 0}, out.data()),
               std::invalid_argument);
  EXPECT_THROW(apply_local_operator({}, SliceView{0, 4, 8, pixels.data(), 0}, out.data()),
               std::invalid_argument);
  EXPECT_THROW(apply_local_operator({LocalOperatorKind::Mean, 4},
                                    SliceView{4, 4, 8, pixels.data(), 0}, out.data()),
               std::invalid_argument);
  EXPECT_THROW(apply_local_operator({}, SliceView{4, 4, 8, pixels.data(), 3}, out.data()),
               std::invalid_argument);
}

}  // namespace
}  // namespace pinhole::processing
