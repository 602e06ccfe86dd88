#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tifffile_shaped.hpp"

namespace pinhole::acquisition::detail {
namespace {

TEST(TifffileShaped, ZcyxMapsChannelsAndZ) {
  const auto s = parse_tifffile_shaped(R"({"axes": "ZCYX", "shape": [3, 2, 20, 24]})", 6, 24, 20);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->size_z, 3);
  EXPECT_EQ(s->size_c, 2);
  // [c * size_z + z] -> page z * 2 + c
  EXPECT_EQ(s->page_of_plane, (std::vector<std::size_t>{0, 2, 4, 1, 3, 5}));
}

TEST(TifffileShaped, CzyxAndPlainZ) {
  const auto czyx = parse_tifffile_shaped(R"({"axes": "CZYX", "shape": [2, 3, 20, 24]})", 6, 24, 20);
  ASSERT_TRUE(czyx);
  EXPECT_EQ(czyx->page_of_plane, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  const auto qyx = parse_tifffile_shaped(R"({"shape": [5, 20, 24]})", 5, 24, 20);
  ASSERT_TRUE(qyx);
  EXPECT_EQ(qyx->size_z, 5);
  EXPECT_EQ(qyx->size_c, 1);
  const auto single = parse_tifffile_shaped(R"({"shape": [1, 20, 24]})", 1, 24, 20);
  ASSERT_TRUE(single);
  EXPECT_EQ(single->size_z, 1);
}

TEST(TifffileShaped, NotOursOrNotMatchingIsIgnored) {
  EXPECT_FALSE(parse_tifffile_shaped("ImageJ=1.53t", 5, 24, 20));
  EXPECT_FALSE(parse_tifffile_shaped("{not json", 5, 24, 20));
  EXPECT_FALSE(parse_tifffile_shaped(R"({"shape": [5, 20, 24]})", 4, 24, 20)) << "page count differs";
  EXPECT_FALSE(parse_tifffile_shaped(R"({"shape": [5, 20, 25]})", 5, 24, 20)) << "width differs";
  EXPECT_FALSE(parse_tifffile_shaped(R"({"shape": "five"})", 5, 24, 20));
}

TEST(TifffileShaped, AmbiguousOrTimeIsAnError) {
  EXPECT_THAT([] { parse_tifffile_shaped(R"({"shape": [5, 2, 20, 24]})", 10, 24, 20); },
              testing::ThrowsMessage<std::runtime_error>(testing::HasSubstr("neither z nor channel")));
  EXPECT_THROW(parse_tifffile_shaped(R"({"axes": "TZYX", "shape": [2, 5, 20, 24]})", 10, 24, 20), std::runtime_error);
}

}  // namespace
}  // namespace pinhole::acquisition::detail
