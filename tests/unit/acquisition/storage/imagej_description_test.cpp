#include <gtest/gtest.h>

#include "imagej_description.hpp"

namespace pinhole::acquisition::detail {
namespace {

TEST(ImageJDescription, KeyValueLines) {
  const auto d = parse_imagej_description("ImageJ=1.53t\r\nimages=6\nchannels=2\nunit=\\u00B5m\nspacing=0.25\nnoequals\n=x\n");
  EXPECT_EQ(d.text("ImageJ"), "1.53t");
  EXPECT_EQ(d.integer("images"), 6);
  EXPECT_EQ(d.integer("channels"), 2);
  EXPECT_EQ(d.text("unit"), "\\u00B5m");
  EXPECT_EQ(d.number("spacing"), 0.25);
  EXPECT_FALSE(d.integer("slices"));
  EXPECT_EQ(d.values.size(), 5u);
}

TEST(ImageJDescription, MalformedNumbersAreErrors) {
  const auto d = parse_imagej_description("ImageJ=1.53t\nimages=6x\nspacing=abc\n");
  EXPECT_THROW(d.integer("images"), std::runtime_error);
  EXPECT_THROW(d.number("spacing"), std::runtime_error);
}

TEST(ImageJDescription, Recognised) {
  EXPECT_TRUE(is_imagej_description("ImageJ=1.53t\n"));
  EXPECT_FALSE(is_imagej_description("<?xml?><OME/>"));
  EXPECT_FALSE(is_imagej_description("{\"shape\": [3, 4]}"));
}

}  // namespace
}  // namespace pinhole::acquisition::detail
