#include "pinhole/drivers/frame.hpp"

#include <cstring>
#include <sstream>

#include <gtest/gtest.h>

#include "pinhole/drivers/device_error.hpp"

using namespace pinhole::drivers;

TEST(Frame, ValueReadsBothPixelFormats) {
  Frame f8{3, 2, PixelFormat::Mono8, {1, 2, 3, 4, 5, 6}, {}};
  EXPECT_EQ(f8.expected_bytes(), 6u);
  EXPECT_EQ(f8.value(2, 1), 6);
  Frame f16{2, 1, PixelFormat::Mono16, std::vector<std::uint8_t>(4), {}};
  const std::uint16_t v[2] = {1000, 65535};
  std::memcpy(f16.pixels.data(), v, 4);
  EXPECT_EQ(f16.expected_bytes(), 4u);
  EXPECT_EQ(f16.value(1, 0), 65535);
}

TEST(DeviceError, NamesDeviceCommandAndReply) {
  const DeviceError e("focus", "MOT_MOVE_ABSOLUTE", "no MOVE_COMPLETED within 5 s");
  EXPECT_STREQ(e.what(), "focus: MOT_MOVE_ABSOLUTE failed: no MOVE_COMPLETED within 5 s");
}

TEST(ValuePrinting, SettingsPrintThemselves) {
  std::ostringstream os;
  os << Roi{10, 20, 256, 128};
  EXPECT_EQ(os.str(), "256x128+10+20");
}
