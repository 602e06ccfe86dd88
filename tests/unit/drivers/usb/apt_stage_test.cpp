// The APT stage driver through the real libusb against the FTDI + APT device
// model on libumockdev.
#include <chrono>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ftdi_apt_model.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/device_error.hpp"
#include "pinhole/drivers/registry.hpp"
#include "pinhole/drivers/usb/apt_codec.hpp"
#include "pinhole/drivers/usb/apt_stage.hpp"
#include "pinhole/drivers/usb/ftdi.hpp"
#include "pinhole/drivers/usb/usb.hpp"

using namespace pinhole;
using drivers::usb::AptStage;
using drivers::usb::AptStageConfig;
using ::testing::HasSubstr;
namespace msg = drivers::usb::apt::msg;
namespace ftdi = drivers::usb::ftdi;

namespace {

AptStageConfig config(const std::string& extra = "") {
  const std::string text =
      "driver: thorlabs-apt\nname: focus\ncounts_per_um: 34.304\ntravel_um: [0, 12000]\n"
      "timeouts_ms: {reply: 300, move: 400, home: 1000}\nusb: {purge_dwell_ms: 0}\n" + extra;
  return AptStageConfig::from_config(drivers::ConfigNode::parse(text, "apt.yaml"));
}

class AptStageTest : public ::testing::Test {
 protected:
  void plug(test::AptModelBehaviour b = {}) { device_ = std::make_unique<test::FtdiAptDevice>(bed_, 2, b); }
  bool waits_for_move(AptStage& stage) {
    for (int i = 0; i < 500; ++i) {
      if (!stage.is_moving()) return true;
    }
    return false;
  }
  test::UsbTestbed bed_;
  std::unique_ptr<test::FtdiAptDevice> device_;
};

bool has_request(const std::vector<test::ControlRecord>& log, std::uint8_t req, std::uint16_t value,
                 std::uint16_t index) {
  for (const auto& r : log) {
    if (r.request == req && r.value == value && r.index == index) return true;
  }
  return false;
}

}  // namespace

TEST_F(AptStageTest, OpensDetachesFtdiSioAndConfiguresTheUart) {
  plug();
  EXPECT_TRUE(device_->kernel_driver_bound());
  AptStage stage(config());
  EXPECT_TRUE(stage.kernel_driver_was_detached());
  EXPECT_FALSE(device_->kernel_driver_bound());
  EXPECT_TRUE(device_->claimed());
  EXPECT_EQ(stage.usb_device().serial, "83000001");
  EXPECT_EQ(stage.usb_device().product, "APT DC Motor Controller");
  const auto log = device_->vendor_requests();
  EXPECT_TRUE(has_request(log, ftdi::SIO_RESET, ftdi::SIO_RESET_SIO, 1));
  EXPECT_TRUE(has_request(log, ftdi::SIO_SET_BAUD_RATE, 0x001a, 0)) << "115200 baud";
  EXPECT_TRUE(has_request(log, ftdi::SIO_SET_DATA, 0x0008, 1)) << "8N1";
  EXPECT_TRUE(has_request(log, ftdi::SIO_SET_FLOW_CTRL, 0, 0x0101)) << "RTS/CTS";
  EXPECT_TRUE(has_request(log, ftdi::SIO_SET_LATENCY_TIMER, 2, 1));
  EXPECT_TRUE(has_request(log, ftdi::SIO_RESET, ftdi::SIO_RESET_PURGE_RX, 1));
  EXPECT_TRUE(has_request(log, ftdi::SIO_RESET, ftdi::SIO_RESET_PURGE_TX, 1));
  // Reset comes first, purges before flow control.
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.front().request, ftdi::SIO_RESET);
  EXPECT_EQ(log.front().value, ftdi::SIO_RESET_SIO);
}

TEST_F(AptStageTest, ReadsHardwareInfoSpanningSeveralUsbPackets) {
  plug();
  AptStage stage(config());
  // HW_GET_INFO is 90 bytes: two 64-byte packets, each with its own status bytes.
  EXPECT_EQ(stage.hardware().serial, 83000001u);
  EXPECT_EQ(stage.hardware().model, "TDC001");
  EXPECT_EQ(stage.hardware().notes, "APT DC Motor Controller");
  EXPECT_EQ(stage.hardware().channels, 1);
  const auto cmds = device_->apt_commands();
  EXPECT_THAT(cmds, ::testing::Contains(msg::HW_REQ_INFO));
  EXPECT_THAT(cmds, ::testing::Contains(msg::MOD_SET_CHANENABLESTATE));
}

TEST_F(AptStageTest, Identify) {
  plug();
  AptStage stage(config());
  stage.identify();
  stage.position_um();  // a round trip so the command has surely arrived
  EXPECT_EQ(device_->identify_count(), 1);
}

TEST_F(AptStageTest, HomesAndReadsPositionBack) {
  plug();
  device_->set_position_counts(5000);
  AptStage stage(config());
  EXPECT_NEAR(stage.position_um(), 5000 / 34.304, 1e-9);
  stage.home();
  EXPECT_EQ(stage.position_um(), 0.0);
  EXPECT_THAT(device_->apt_commands(), ::testing::Contains(msg::MOT_MOVE_HOME));
}

TEST_F(AptStageTest, AbsoluteMovesInEncoderCountsFromTheProfile) {
  plug();
  AptStage stage(config());
  stage.move_to(100.0);
  EXPECT_TRUE(stage.is_moving());
  ASSERT_TRUE(waits_for_move(stage));
  EXPECT_EQ(device_->move_targets(), (std::vector<std::int32_t>{3430}));
  EXPECT_NEAR(stage.position_um(), 3430 / 34.304, 1e-9);
  stage.move_to(2.5);
  ASSERT_TRUE(waits_for_move(stage));
  EXPECT_EQ(device_->move_targets().back(), 86);  // 2.5 * 34.304 = 85.76
  ASSERT_TRUE(stage.last_status());
  EXPECT_FALSE(stage.last_status()->moving());
}

TEST_F(AptStageTest, TravelLimitsAreCheckedBeforeAnythingIsSent) {
  plug();
  AptStage stage(config());
  const auto before = device_->apt_commands().size();
  try {
    stage.move_to(12000.5);
    FAIL() << "no error";
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.device(), "focus");
    EXPECT_THAT(e.command(), HasSubstr("MOT_MOVE_ABSOLUTE"));
    EXPECT_THAT(e.reply(), HasSubstr("outside travel [0, 12000]"));
  }
  EXPECT_THROW(stage.move_to(-0.1), drivers::DeviceError);
  EXPECT_THROW(stage.move_to(std::nan("")), drivers::DeviceError);
  stage.position_um();
  EXPECT_EQ(device_->apt_commands().size(), before + 1);  // only the position request
  EXPECT_TRUE(device_->move_targets().empty());
}

TEST_F(AptStageTest, UnsolicitedStatusUpdatesAndIdlePacketsAreTolerated) {
  test::AptModelBehaviour b;
  b.status_updates = true;
  b.idle_status_packets = true;  // every empty IN returns 01 60 at once, like a real FT232
  plug(b);
  AptStage stage(config());
  EXPECT_EQ(stage.hardware().model, "TDC001");
  stage.move_to(10.0);
  ASSERT_TRUE(waits_for_move(stage));
  EXPECT_NEAR(stage.position_um(), 343 / 34.304, 1e-9);
}

TEST_F(AptStageTest, AMoveThatNeverCompletesTimesOutAndStops) {
  test::AptModelBehaviour b;
  b.complete_moves = false;
  plug(b);
  AptStage stage(config());
  stage.move_to(50.0);
  try {
    while (stage.is_moving()) {
    }
    FAIL() << "the move ended";
  } catch (const drivers::TimeoutError& e) {
    EXPECT_THAT(e.command(), HasSubstr("MOT_MOVE_ABSOLUTE to 50.0000 um"));
    EXPECT_THAT(e.reply(), HasSubstr("no MOT_MOVE_COMPLETED within 400 ms"));
  }
  EXPECT_THAT(device_->apt_commands(), ::testing::Contains(msg::MOT_MOVE_STOP));
  EXPECT_FALSE(stage.is_moving());
}

TEST_F(AptStageTest, AGarbageReplyNamesTheCommandAndShowsTheBytes) {
  test::AptModelBehaviour b;
  b.garbage_position_reply = true;
  plug(b);
  AptStage stage(config());
  try {
    stage.position_um();
    FAIL() << "no error";
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.command(), "MOT_REQ_POSCOUNTER");
    EXPECT_THAT(e.reply(), HasSubstr("malformed reply"));
    EXPECT_THAT(e.reply(), HasSubstr("12 04 06 00 7e 50"));
  }
}

TEST_F(AptStageTest, AnUnexpectedReplyIsAnError) {
  test::AptModelBehaviour b;
  b.wrong_reply_to_position = true;
  plug(b);
  AptStage stage(config());
  try {
    stage.position_um();
    FAIL() << "no error";
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.command(), "MOT_REQ_POSCOUNTER");
    EXPECT_THAT(e.reply(), HasSubstr("unexpected reply HW_GET_INFO while waiting for MOT_GET_POSCOUNTER"));
  }
}

TEST_F(AptStageTest, UnplugMidScanIsADeviceErrorNamingTheMove) {
  test::AptModelBehaviour b;
  b.unplug_on_move = 3;
  plug(b);
  AptStage stage(config());
  for (double z : {10.0, 20.0}) {
    stage.move_to(z);
    ASSERT_TRUE(waits_for_move(stage));
    stage.position_um();
  }
  stage.move_to(30.0);
  try {
    while (stage.is_moving()) {
    }
    FAIL() << "the move ended";
  } catch (const drivers::DeviceError& e) {
    EXPECT_THAT(e.command(), HasSubstr("MOT_MOVE_ABSOLUTE to 30.0000 um"));
    EXPECT_THAT(e.reply(), HasSubstr("unplugged"));
  }
  EXPECT_THROW(stage.position_um(), drivers::DeviceError);
}

TEST_F(AptStageTest, UnplugWhileWaitingForAReply) {
  plug();
  AptStage stage(config());
  device_->unplug();
  try {
    stage.position_um();
    FAIL() << "no error";
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.command(), "MOT_REQ_POSCOUNTER");
    EXPECT_THAT(e.reply(), HasSubstr("LIBUSB_ERROR_NO_DEVICE"));
  }
}

TEST_F(AptStageTest, FindsTheControllerBySerialAmongSeveral) {
  plug();
  test::AptModelBehaviour other;
  other.serial = "83999999";
  other.apt_serial = 83999999;
  other.model = "KDC101";
  test::FtdiAptDevice second(bed_, 3, other);
  AptStage stage(config("serial: \"83999999\"\n"));
  EXPECT_EQ(stage.hardware().model, "KDC101");
  EXPECT_EQ(stage.usb_device().serial, "83999999");
  const auto listed = drivers::usb::list_apt_controllers();
  ASSERT_EQ(listed.size(), 2u);
}

TEST_F(AptStageTest, WithoutASerialTwoControllersAreRefusedNotGuessed) {
  plug();
  test::AptModelBehaviour other;
  other.serial = "83999999";
  other.apt_serial = 83999999;
  test::FtdiAptDevice second(bed_, 3, other);
  try {
    AptStage stage(config());
    FAIL() << "opened one of two controllers without a serial";
  } catch (const drivers::DeviceError& e) {
    EXPECT_THAT(e.command(), HasSubstr("open 0403:faf0"));
    EXPECT_THAT(e.reply(), HasSubstr("2 devices 0403:faf0 attached"));
    EXPECT_THAT(e.reply(), HasSubstr("serial 83000001"));
    EXPECT_THAT(e.reply(), HasSubstr("serial 83999999"));
    EXPECT_THAT(e.reply(), HasSubstr("`serial`"));
  }
  // The serial settles it, and a single controller needs none.
  EXPECT_EQ(AptStage(config("serial: \"83000001\"\n")).usb_device().serial, "83000001");
}

TEST_F(AptStageTest, AMissingSerialListsWhatIsAttached) {
  plug();
  try {
    AptStage stage(config("serial: \"12345678\"\n"));
    FAIL() << "opened";
  } catch (const drivers::DeviceError& e) {
    EXPECT_THAT(e.command(), HasSubstr("open 0403:faf0 serial 12345678"));
    EXPECT_THAT(e.reply(), HasSubstr("serial 83000001"));
  }
}

TEST_F(AptStageTest, NoControllerAttached) {
  EXPECT_THROW(AptStage stage(config()), drivers::DeviceError);
  EXPECT_TRUE(drivers::usb::list_apt_controllers().empty());
}

TEST_F(AptStageTest, BuiltThroughTheRegistry) {
  plug();
  drivers::Registry registry;
  drivers::usb::register_drivers(registry);
  const auto profile = drivers::ConfigNode::parse(
      "stage:\n  driver: thorlabs-apt\n  counts_per_um: 34.304\n  travel_um: [0, 100]\n"
      "  usb: {purge_dwell_ms: 0}\n", "rig.yaml");
  drivers::DeviceContext context(profile);
  auto stage = registry.make_stage(profile.child("stage"), context);
  EXPECT_EQ(stage->driver(), "thorlabs-apt");
  EXPECT_EQ(stage->limits().max_um, 100.0);
}

TEST(AptStageConfig, StrictProfileErrors) {
  auto parse = [](const std::string& body) {
    return AptStageConfig::from_config(drivers::ConfigNode::parse(body, "apt.yaml"));
  };
  const std::string base = "driver: thorlabs-apt\ncounts_per_um: 34.304\ntravel_um: [0, 100]\n";
  EXPECT_NO_THROW(parse(base));
  auto message = [&](const std::string& body) {
    try {
      parse(body);
    } catch (const drivers::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message(base + "speed: 3\n"), HasSubstr("speed"));
  EXPECT_THAT(message("driver: thorlabs-apt\ntravel_um: [0, 100]\n"), HasSubstr("counts_per_um is required"));
  EXPECT_THAT(message(base + "channel: 9\n"), HasSubstr("apt.yaml:4"));
  EXPECT_THAT(message("driver: thorlabs-apt\ncounts_per_um: 34.304\ntravel_um: [100, 0]\n"), HasSubstr("min < max"));
  EXPECT_THAT(message("driver: thorlabs-apt\ncounts_per_um: 1000\ntravel_um: [0, 1e7]\n"), HasSubstr("32-bit"));
  EXPECT_THAT(message(base + "usb: {id: 0403-faf0}\n"), HasSubstr("VID:PID"));
  EXPECT_THAT(message(base + "timeouts_ms: {reply: 0}\n"), HasSubstr("reply"));
  const auto c = parse(base + "usb: {id: \"1234:abcd\", latency_timer_ms: 16}\nserial: \"83000001\"\n");
  EXPECT_EQ(c.usb.vendor_id, 0x1234);
  EXPECT_EQ(c.usb.product_id, 0xabcd);
  EXPECT_EQ(c.usb.latency_timer_ms, 16);
  EXPECT_EQ(c.usb.serial, "83000001");
}
