// The Aravis detector against Aravis's in-process Fake camera: no sockets,
// fast; covers configuration, frame integrity, statistics and profile errors.
#include <arv.h>
#include <glib.h>

#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "frame_checks.hpp"
#include "pinhole/drivers/aravis/aravis.hpp"
#include "pinhole/drivers/aravis/aravis_detector.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/device_error.hpp"

using namespace pinhole;
using drivers::aravis::AravisConfig;
using drivers::aravis::AravisDetector;
using ::testing::HasSubstr;

namespace {

AravisConfig fake(const std::string& extra = "") {
  return AravisConfig::from_config(drivers::ConfigNode::parse(
      "driver: aravis\nname: cam\nfake_interface: true\ndevice: {id: Fake_1}\nbuffers: 4\n" + extra, "cam.yaml"));
}

drivers::DetectorSettings settings(std::uint32_t w = 64, std::uint32_t h = 48,
                                   drivers::PixelFormat f = drivers::PixelFormat::Mono8) {
  drivers::DetectorSettings s;
  s.roi = {0, 0, w, h};
  s.format = f;
  s.exposure_us = 10000;
  s.gain = 0;
  s.trigger = drivers::TriggerMode::FreeRun;
  return s;
}

}  // namespace

TEST(AravisFake, OpensAndReadsIdentity) {
  AravisDetector cam(fake());
  EXPECT_EQ(cam.driver(), "aravis");
  EXPECT_EQ(cam.name(), "cam");
  EXPECT_EQ(cam.vendor(), "Aravis");
  EXPECT_FALSE(cam.model().empty());
  EXPECT_FALSE(cam.serial().empty());
  // The fake has only the older feature names; the driver picks them.
  EXPECT_EQ(cam.exposure_feature(), "ExposureTimeAbs");
  EXPECT_EQ(cam.gain_feature(), "GainRaw");
}

TEST(AravisFake, Mono8FramesOfExactlyTheConfiguredSize) {
  AravisDetector cam(fake());
  cam.configure(settings(64, 48));
  cam.start();
  std::uint64_t last = 0;
  for (int i = 0; i < 5; ++i) {
    cam.trigger();
    const drivers::Frame f = cam.grab(std::chrono::milliseconds(2000));
    EXPECT_EQ(f.width, 64u);
    EXPECT_EQ(f.height, 48u);
    EXPECT_EQ(f.format, drivers::PixelFormat::Mono8);
    EXPECT_EQ(f.pixels.size(), 64u * 48u);
    EXPECT_EQ(test::pattern_problem(f), "");
    EXPECT_EQ(f.value(0, 0), f.meta.sequence % 255) << "pattern follows the frame id";
    EXPECT_GT(f.meta.sequence, last);
    EXPECT_GT(f.meta.detector_time_s, 0.0);
    last = f.meta.sequence;
  }
  cam.stop();
  const auto st = cam.statistics();
  EXPECT_EQ(st.delivered, 5u);
  EXPECT_GE(st.success, 5u);
  EXPECT_EQ(st.wrong_geometry, 0u);
  EXPECT_GE(st.stream.at("n_completed_buffers"), 5u);
}

TEST(AravisFake, Mono16Frames) {
  AravisDetector cam(fake());
  cam.configure(settings(32, 16, drivers::PixelFormat::Mono16));
  cam.start();
  const drivers::Frame f = cam.grab(std::chrono::milliseconds(2000));
  EXPECT_EQ(f.format, drivers::PixelFormat::Mono16);
  EXPECT_EQ(f.pixels.size(), 32u * 16u * 2u);
  EXPECT_EQ(test::pattern_problem(f), "");
  cam.stop();
}

TEST(AravisFake, RoiWithOffset) {
  AravisDetector cam(fake());
  auto s = settings(100, 50);
  s.roi.x = 8;
  s.roi.y = 4;
  cam.configure(s);
  EXPECT_EQ(cam.settings().roi, s.roi);
  cam.start();
  const drivers::Frame f = cam.grab(std::chrono::milliseconds(2000));
  EXPECT_EQ(f.width, 100u);
  EXPECT_EQ(f.height, 50u);
  cam.stop();
}

TEST(AravisFake, SettingsOutsideTheCameraRangesAreDeviceErrors) {
  AravisDetector cam(fake());
  auto s = settings();
  s.exposure_us = 5;  // the fake's ExposureTimeAbs starts at 10 us
  try {
    cam.configure(s);
    FAIL() << "accepted";
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.device(), "cam");
    EXPECT_THAT(e.command(), HasSubstr("ExposureTimeAbs = 5 us"));
    EXPECT_THAT(e.reply(), HasSubstr("outside [10"));
  }
  s = settings();
  s.gain = 11;
  EXPECT_THROW(cam.configure(s), drivers::DeviceError);
  s.gain = 2.5;
  EXPECT_THROW(cam.configure(s), drivers::DeviceError);
  s = settings();
  s.offset = 8;  // no BlackLevel on the fake
  EXPECT_THROW(cam.configure(s), drivers::DeviceError);
  s = settings(4096, 4096);  // beyond the sensor
  EXPECT_THROW(cam.configure(s), drivers::DeviceError);
  EXPECT_THROW(cam.start(), drivers::DeviceError) << "never configured successfully";
}

TEST(AravisFake, GainChangesTheImage) {
  AravisDetector cam(fake());
  auto s = settings();
  s.gain = 1;  // pattern x (1 + GainRaw) = x2
  cam.configure(s);
  cam.start();
  const drivers::Frame f = cam.grab(std::chrono::milliseconds(2000));
  EXPECT_EQ(f.value(0, 0), (f.meta.sequence % 255) * 2 % 256);
  cam.stop();
}

TEST(AravisFake, ConfigureWhileRunningIsRefused) {
  AravisDetector cam(fake());
  cam.configure(settings());
  cam.start();
  EXPECT_THROW(cam.configure(settings()), drivers::DeviceError);
  cam.stop();
  EXPECT_NO_THROW(cam.configure(settings(32, 32)));
}

TEST(AravisFake, StopAndRestart) {
  AravisDetector cam(fake());
  cam.configure(settings());
  for (int round = 0; round < 3; ++round) {
    cam.start();
    EXPECT_EQ(cam.grab(std::chrono::milliseconds(2000)).pixels.size(), 64u * 48u);
    cam.stop();
  }
}

TEST(AravisFake, FreeRunTriggerDropsFramesExposedBeforeIt) {
  AravisDetector cam(fake("frame_rate_hz: 200\n"));
  cam.configure(settings());
  cam.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // buffers fill up meanwhile
  const auto before = g_get_real_time();
  cam.trigger();
  const drivers::Frame f = cam.grab(std::chrono::milliseconds(2000));
  EXPECT_GE(f.meta.detector_time_s * 1e6, static_cast<double>(before) - 1.0);
  EXPECT_GT(cam.statistics().stale, 0u);
  cam.stop();
}

TEST(AravisFake, UnknownCameraIsADeviceError) {
  auto c = fake();
  c.device = "Fake_9";
  try {
    AravisDetector cam(c);
    FAIL() << "opened";
  } catch (const drivers::DeviceError& e) {
    EXPECT_THAT(e.command(), HasSubstr("open id Fake_9"));
  }
  c.select = AravisConfig::Select::Serial;
  c.device = "NOPE";
  try {
    AravisDetector cam(c);
    FAIL() << "opened";
  } catch (const drivers::DeviceError& e) {
    EXPECT_THAT(e.command(), HasSubstr("open serial NOPE"));
    EXPECT_THAT(e.reply(), HasSubstr("Fake_1"));
  }
}

TEST(AravisFake, OpenBySerial) {
  auto c = fake();
  std::string serial;
  {
    AravisDetector probe(c);
    serial = probe.serial();
  }
  c.select = AravisConfig::Select::Serial;
  c.device = serial;
  AravisDetector cam(c);
  EXPECT_EQ(cam.serial(), serial);
}

TEST(AravisFake, BuiltThroughTheRegistry) {
  drivers::Registry registry;
  drivers::aravis::register_drivers(registry);
  const auto profile = drivers::ConfigNode::parse(
      "detector:\n  driver: aravis\n  fake_interface: true\n  device: {id: Fake_1}\n", "rig.yaml");
  drivers::DeviceContext context(profile);
  auto det = registry.make_detector(profile.child("detector"), context);
  EXPECT_EQ(det->driver(), "aravis");
  EXPECT_EQ(det->name(), "camera");
}

TEST(AravisConfig, StrictProfileErrors) {
  auto message = [](const std::string& body) {
    try {
      AravisConfig::from_config(drivers::ConfigNode::parse("driver: aravis\n" + body, "cam.yaml"));
    } catch (const drivers::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("device: {serial: \"123\"}\n"), "no error");
  EXPECT_THAT(message("exposure: 3\n"), HasSubstr("exposure"));
  EXPECT_THAT(message("device: {id: a, serial: b}\n"), HasSubstr("exactly one"));
  EXPECT_THAT(message("device: {port: 3}\n"), HasSubstr("port"));
  EXPECT_THAT(message("buffers: 1\n"), HasSubstr("cam.yaml:2"));
  EXPECT_THAT(message("trigger: hardware\n"), HasSubstr("plan, software, free-run"));
  EXPECT_THAT(message("gv: {packet_size: 10}\n"), HasSubstr("packet_size"));
  const auto c = AravisConfig::from_config(drivers::ConfigNode::parse(
      "driver: aravis\ndevice: {address: 10.0.0.2}\ntrigger: software\nbuffers: 32\ngv: {packet_resend: false}\n",
      "cam.yaml"));
  EXPECT_EQ(c.select, AravisConfig::Select::Address);
  EXPECT_EQ(c.device, "10.0.0.2");
  EXPECT_EQ(c.trigger, drivers::TriggerMode::Software);
  EXPECT_EQ(c.buffers, 32);
  EXPECT_FALSE(c.packet_resend);
}

TEST(AravisFake, IdentityIsTheCamerasOwnFeatures) {
  AravisDetector cam(fake());
  auto* native = static_cast<ArvCamera*>(cam.native_camera());
  const drivers::DeviceIdentity id = cam.identity();
  EXPECT_EQ(id.vendor, arv_camera_get_vendor_name(native, nullptr));
  EXPECT_EQ(id.model, arv_camera_get_model_name(native, nullptr));
  EXPECT_EQ(id.serial, arv_camera_get_device_serial_number(native, nullptr));
  // The fake has DeviceVersion, not the newer DeviceFirmwareVersion.
  EXPECT_EQ(id.firmware, arv_camera_get_string(native, "DeviceVersion", nullptr));
  EXPECT_FALSE(id.firmware.empty());
  EXPECT_EQ(id.connection, "Aravis Fake_1");
}

TEST(AravisFake, CountersAddUpOverAcquisitionsWithTheStreamStatistics) {
  AravisDetector cam(fake());
  cam.configure(settings(32, 16));
  for (int round = 0; round < 2; ++round) {
    cam.start();
    for (int i = 0; i < 3; ++i) {
      cam.trigger();
      cam.grab(std::chrono::milliseconds(2000));
    }
    cam.stop();
  }
  const drivers::DetectorCounters c = cam.counters();
  EXPECT_EQ(c.frames.at("delivered"), 6u);
  EXPECT_EQ(c.frames.at("wrong_geometry"), 0u);
  EXPECT_GE(c.stream.at("n_completed_buffers"), 6u) << "summed over both streams";
  EXPECT_GE(c.stream.at("n_completed_buffers"), cam.statistics().stream.at("n_completed_buffers") + 3)
      << "more than the last stream alone";
  EXPECT_TRUE(c.stream.count("n_failures"));
  EXPECT_TRUE(c.stream.count("n_underruns"));
}
