// The Aravis detector against Aravis's in-process Fake camera: no sockets,
// fast; covers configuration, frame integrity, statistics and profile errors.
#include <arv.h>
#include <glib.h>

#include <functional>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "frame_checks.hpp"
#include "temp_file.hpp"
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

std::string device_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const drivers::DeviceError& e) {
    return e.command() + " | " + e.reply();
  }
  return "no error";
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

// The camera changes its image size behind the driver's back (another client,
// a camera that ignores a write): buffers too small come back SIZE_MISMATCH,
// images of another size are dropped as wrong geometry; neither reaches the caller.
TEST(AravisFake, FramesOfAnotherSizeAreCountedAndNeverDelivered) {
  AravisDetector cam(fake());  // 4 buffers
  cam.configure(settings(64, 48));
  cam.start();
  EXPECT_EQ(cam.grab(std::chrono::milliseconds(2000)).pixels.size(), 64u * 48u);
  auto* native = static_cast<ArvCamera*>(cam.native_camera());
  for (const auto& [w, h] : {std::pair{128, 96}, std::pair{32, 24}}) {
    GError* e = nullptr;
    arv_camera_set_region(native, 0, 0, w, h, &e);
    ASSERT_EQ(e, nullptr) << e->message;
    const auto before = cam.statistics();
    // Whatever arrives now is of the wrong size: grab() keeps waiting.
    EXPECT_THROW(cam.grab(std::chrono::milliseconds(300)), drivers::TimeoutError) << w << "x" << h;
    const auto after = cam.statistics();
    EXPECT_EQ(after.delivered, before.delivered);
    EXPECT_GT(after.size_mismatch + after.wrong_geometry, before.size_mismatch + before.wrong_geometry)
        << w << "x" << h << " frames were not counted";
  }
  const auto st = cam.statistics();
  EXPECT_GT(st.size_mismatch, 0u) << "128x96 images do not fit the 64x48 buffers";
  EXPECT_GT(st.wrong_geometry, 0u) << "32x24 images fit the buffers and are dropped by size";
  cam.stop();
  const drivers::DetectorCounters c = cam.counters();
  EXPECT_EQ(c.frames.at("delivered"), 1u);
  EXPECT_EQ(c.frames.at("wrong_geometry"), st.wrong_geometry);
  EXPECT_EQ(c.frames.at("size_mismatch"), st.size_mismatch);
}

TEST(AravisFake, EveryFrameNamesTheCameraItCameFrom) {
  AravisDetector cam(fake());
  cam.configure(settings(16, 8));
  cam.start();
  const drivers::Frame f = cam.grab(std::chrono::milliseconds(2000));
  cam.stop();
  EXPECT_EQ(f.meta.detector.driver, "aravis");
  EXPECT_EQ(f.meta.detector.name, "cam");
  EXPECT_EQ(f.meta.detector.identity, cam.identity());
  EXPECT_EQ(f.meta.detector.identity.vendor, "Aravis");
  EXPECT_FALSE(f.meta.detector.identity.serial.empty());
}

// Cameras following the newer SFNC names have ExposureTime and
// DeviceFirmwareVersion instead of the fake's ExposureTimeAbs and
// DeviceVersion: the fake's own GenICam description with those features
// renamed makes such a camera (the registers behind them are the same).
TEST(AravisFake, ACameraWithTheNewerFeatureNames) {
  std::string xml;
  {
    AravisDetector probe(fake());
    size_t size = 0;
    const char* text = arv_device_get_genicam_xml(
        arv_camera_get_device(static_cast<ArvCamera*>(probe.native_camera())), &size);
    ASSERT_NE(text, nullptr);
    xml.assign(text, size);
  }
  const auto rename = [&](const std::string& from, const std::string& to) {
    std::size_t n = 0;
    for (std::size_t at = 0; (at = xml.find(from, at)) != std::string::npos; at += to.size(), ++n) {
      xml.replace(at, from.size(), to);
    }
    return n;
  };
  ASSERT_GT(rename("ExposureTimeAbs", "ExposureTime"), 0u);
  ASSERT_GT(rename("DeviceVersion", "DeviceFirmwareVersion"), 0u);
  // A float Gain (in dB on real cameras) over the fake's integer GainRaw register.
  const auto end = xml.rfind("</RegisterDescription>");
  ASSERT_NE(end, std::string::npos);
  xml.insert(end, "<Float Name=\"Gain\" NameSpace=\"Standard\"><pValue>GainRaw</pValue>"
                  "<Min>0</Min><Max>10</Max></Float>\n");
  test::TempDir dir;
  const auto file = dir.write("newer-names.xml", xml);
  arv_set_fake_camera_genicam_filename(file.c_str());
  struct Restore {
    ~Restore() { arv_set_fake_camera_genicam_filename(nullptr); }
  } restore;

  AravisDetector cam(fake());
  auto* native = static_cast<ArvCamera*>(cam.native_camera());
  ASSERT_TRUE(arv_camera_is_feature_available(native, "ExposureTime", nullptr));
  EXPECT_FALSE(arv_camera_is_feature_available(native, "ExposureTimeAbs", nullptr));
  EXPECT_EQ(cam.exposure_feature(), "ExposureTime");
  EXPECT_EQ(cam.gain_feature(), "Gain") << "the float Gain is preferred to GainRaw";
  EXPECT_EQ(cam.identity().firmware, arv_camera_get_string(native, "DeviceFirmwareVersion", nullptr));
  EXPECT_FALSE(cam.identity().firmware.empty());
  auto s = settings(32, 16);
  s.exposure_us = 20000;
  s.gain = 11;
  EXPECT_THAT(device_error_of([&] { cam.configure(s); }), HasSubstr("Gain = 11 dB | outside [0, 10] dB"));
  s.gain = 2;
  cam.configure(s);
  EXPECT_EQ(arv_camera_get_float(native, "ExposureTime", nullptr), 20000.0);
  EXPECT_EQ(arv_camera_get_integer(native, "GainRaw", nullptr), 2);
  cam.start();
  const drivers::Frame f = cam.grab(std::chrono::milliseconds(2000));
  EXPECT_EQ(f.pixels.size(), 32u * 16u);
  EXPECT_EQ(f.meta.detector.identity.firmware, cam.identity().firmware);
  cam.stop();
}
