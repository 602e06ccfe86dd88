#include "pinhole/acquisition/daemon/frame_png.hpp"

#include <png.h>

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

namespace pinhole::acquisition::daemon {
namespace {

std::vector<std::uint8_t> decode(const std::string& png, std::uint32_t& width, std::uint32_t& height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  EXPECT_TRUE(png_image_begin_read_from_memory(&image, png.data(), png.size())) << image.message;
  image.format = PNG_FORMAT_GRAY;
  width = image.width;
  height = image.height;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(image));
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) << image.message;
  return pixels;
}

TEST(FramePng, Mono8RoundTripsExactly) {
  drivers::Frame frame;
  frame.width = 5;
  frame.height = 3;
  frame.format = drivers::PixelFormat::Mono8;
  for (int i = 0; i < 15; ++i) frame.pixels.push_back(static_cast<std::uint8_t>(i * 17));
  const std::string png = encode_frame_png(frame);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  std::uint32_t w = 0, h = 0;
  EXPECT_EQ(decode(png, w, h), frame.pixels);
  EXPECT_EQ(w, 5u);
  EXPECT_EQ(h, 3u);
}

TEST(FramePng, Mono16IsStretchedFromDarkestToBrightest) {
  drivers::Frame frame;
  frame.width = 3;
  frame.height = 1;
  frame.format = drivers::PixelFormat::Mono16;
  const std::uint16_t values[3] = {1000, 1500, 2000};
  frame.pixels.resize(6);
  std::memcpy(frame.pixels.data(), values, 6);
  std::uint32_t w = 0, h = 0;
  EXPECT_EQ(decode(encode_frame_png(frame), w, h), (std::vector<std::uint8_t>{0, 128, 255}));
}

TEST(FramePng, RefusesAFrameShorterThanItsSize) {
  drivers::Frame frame;
  frame.width = 4;
  frame.height = 4;
  frame.pixels.resize(3);
  EXPECT_THROW(encode_frame_png(frame), std::runtime_error);
}

TEST(FramePng, RefusesAnEmptyFrame) {
  drivers::Frame frame;
  frame.format = drivers::PixelFormat::Mono8;
  EXPECT_THROW(encode_frame_png(frame), std::runtime_error);
}

// A full-size frame with structure, as the preview serves it: libpng reads
// back every pixel.
TEST(FramePng, LargeFrameRoundTripsExactly) {
  drivers::Frame frame;
  frame.width = 512;
  frame.height = 384;
  frame.format = drivers::PixelFormat::Mono8;
  for (std::uint32_t y = 0; y < frame.height; ++y) {
    for (std::uint32_t x = 0; x < frame.width; ++x) {
      frame.pixels.push_back(static_cast<std::uint8_t>((x * x + 3 * y * x + 7 * y) % 251));
    }
  }
  std::uint32_t w = 0, h = 0;
  EXPECT_EQ(decode(encode_frame_png(frame), w, h), frame.pixels);
  EXPECT_EQ(w, 512u);
  EXPECT_EQ(h, 384u);
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
