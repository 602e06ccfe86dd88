#include "measure/slice_labels.hpp"

#include <gtest/gtest.h>

namespace pinhole::processing {
namespace {

// A padded 4x4 slice (2x2 real pixels) with a diagonal pair of in-pixels.
struct Diagonal {
  std::vector<float> values = std::vector<float>(16, 0.f);
  std::vector<std::uint8_t> in = std::vector<std::uint8_t>(16, 0);
  Diagonal(float a, float c, float out) {
    values[5] = a;
    values[10] = c;
    values[6] = values[9] = out;
    for (int i = 0; i < 16; ++i) in[i] = values[i] >= 100;
  }
};

TEST(SliceLabels, DiagonalsJoinExactlyWhenTheFaceDecisionJoinsThem) {
  // Strong in-corners: the saddle is above iso, the asymptotic decider joins.
  const Diagonal strong(250, 250, 0);
  auto l = mc::label_slice(strong.values.data(), strong.in.data(), 4, 4, 100,
                           AmbiguityMode::Asymptotic);
  EXPECT_EQ(l.label[5], l.label[10]);
  // Weak in-corners: separated (the out-pixels join across instead, but they
  // are joined through the padding ring anyway).
  const Diagonal weak(110, 110, 0);
  l = mc::label_slice(weak.values.data(), weak.in.data(), 4, 4, 100, AmbiguityMode::Asymptotic);
  EXPECT_NE(l.label[5], l.label[10]);
  EXPECT_EQ(l.count, 3);
  // Fixed modes.
  l = mc::label_slice(weak.values.data(), weak.in.data(), 4, 4, 100, AmbiguityMode::LargerVolume);
  EXPECT_EQ(l.label[5], l.label[10]);
  l = mc::label_slice(strong.values.data(), strong.in.data(), 4, 4, 100,
                      AmbiguityMode::SmallerVolume);
  EXPECT_NE(l.label[5], l.label[10]);
}

TEST(SliceLabels, CountsVoxelsAndFlagsTheBorderInRasterOrder) {
  // 5x3 real pixels, padded 7x5: a 2-pixel object touching x = 0, one interior pixel.
  std::vector<float> v(35, 0.f);
  std::vector<std::uint8_t> in(35, 0);
  auto set = [&](int x, int y) {
    v[(y + 1) * 7 + x + 1] = 200;
    in[(y + 1) * 7 + x + 1] = 1;
  };
  set(0, 1);
  set(0, 2);
  set(3, 1);
  const auto l = mc::label_slice(v.data(), in.data(), 7, 5, 100, AmbiguityMode::Asymptotic);
  ASSERT_EQ(l.count, 3);  // background, edge object, interior object
  EXPECT_EQ(l.label[0], 0);
  EXPECT_FALSE(l.is_in[0]);
  EXPECT_TRUE(l.edge[0]);
  const int edge_obj = l.label[2 * 7 + 1], inner = l.label[2 * 7 + 4];
  EXPECT_EQ(edge_obj, 1);
  EXPECT_EQ(inner, 2);
  EXPECT_EQ(l.voxels[edge_obj], 2u);
  EXPECT_EQ(l.voxels[inner], 1u);
  EXPECT_TRUE(l.edge[edge_obj]);
  EXPECT_FALSE(l.edge[inner]);
}

}  // namespace
}  // namespace pinhole::processing
