// The Aravis detector against `arv-fake-gv-camera-0.8` over GigE Vision on
// loopback, in this test process's own network namespace: discovery, software
// trigger, 16-bit frames, packet loss.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "fake_gv_camera.hpp"
#include "frame_checks.hpp"
#include "pinhole/drivers/aravis/aravis_detector.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/device_error.hpp"

using namespace pinhole;
using drivers::aravis::AravisConfig;
using drivers::aravis::AravisDetector;
using ::testing::HasSubstr;
using std::chrono::milliseconds;

namespace {

AravisConfig camera(const std::string& device = "{address: 127.0.0.1}", const std::string& extra = "") {
  return AravisConfig::from_config(
      drivers::ConfigNode::parse("driver: aravis\nname: gv\nbuffers: 8\ndevice: " + device + "\n" + extra, "gv.yaml"));
}

drivers::DetectorSettings settings(std::uint32_t w, std::uint32_t h, drivers::PixelFormat f,
                                   drivers::TriggerMode t) {
  drivers::DetectorSettings s;
  s.roi = {0, 0, w, h};
  s.format = f;
  s.exposure_us = 10000;
  s.trigger = t;
  return s;
}

// Starts a fake GV camera per test, or explains why GigE Vision cannot run here.
class AravisGv : public ::testing::Test {
 protected:
  void start_camera(int lost_per_thousand = 0) {
    if (!test::in_private_netns()) {
      std::printf("[ NOTE     ] no private network namespace (%s): GigE Vision tests skipped; "
                  "the in-process Fake covers the driver in drivers_aravis_fake_tests\n",
                  test::netns_problem().c_str());
      GTEST_SKIP() << "unshare -n not permitted: " << test::netns_problem();
    }
    camera_ = std::make_unique<test::FakeGvCamera>("GVTEST01", lost_per_thousand);
  }
  std::unique_ptr<test::FakeGvCamera> camera_;
};

}  // namespace

TEST_F(AravisGv, OpensByAddressIdAndSerial) {
  start_camera();
  if (IsSkipped()) return;
  // One client at a time: a GigE Vision camera grants control to one.
  std::string device_id;
  {
    AravisDetector by_address(camera());
    EXPECT_EQ(by_address.serial(), "GVTEST01");
    EXPECT_EQ(by_address.vendor(), "Aravis");
    device_id = by_address.device_id();
  }
  // GigE Vision discovery on the namespace's loopback finds it, with its Aravis id.
  std::string id;
  for (const auto& c : drivers::aravis::list_aravis_cameras()) {
    if (c.serial == "GVTEST01" && c.protocol == "GigEVision" && c.address == "127.0.0.1") id = c.id;
  }
  ASSERT_FALSE(id.empty()) << "discovery did not list the fake camera";
  {
    AravisDetector by_id(camera("{id: \"" + id + "\"}"));
    EXPECT_EQ(by_id.serial(), "GVTEST01");
  }
  AravisDetector by_serial(camera("{serial: GVTEST01}"));
  EXPECT_EQ(by_serial.device_id(), device_id);
}

TEST_F(AravisGv, WithoutADeviceOneCameraIsOpenedAndTwoAreRefused) {
  start_camera();
  if (IsSkipped()) return;
  auto any_camera = [](bool with_fake) {
    return AravisConfig::from_config(drivers::ConfigNode::parse(
        std::string("driver: aravis\nname: gv\nbuffers: 8\n") + (with_fake ? "fake_interface: true\n" : ""),
        "gv.yaml"));
  };
  {
    AravisDetector only(any_camera(false));
    EXPECT_EQ(only.serial(), "GVTEST01");
  }
  // Aravis's in-process Fake camera beside the GigE Vision one: two cameras.
  try {
    AravisDetector ambiguous(any_camera(true));
    FAIL() << "opened " << ambiguous.serial() << " of two cameras without a device";
  } catch (const drivers::DeviceError& e) {
    EXPECT_THAT(e.reply(), HasSubstr("2 cameras found"));
    EXPECT_THAT(e.reply(), HasSubstr("GVTEST01"));
    EXPECT_THAT(e.reply(), HasSubstr("Fake_1"));
    EXPECT_THAT(e.reply(), HasSubstr("device: {serial: ...}"));
  }
}

TEST_F(AravisGv, SoftwareTriggerGivesOneFramePerTrigger) {
  start_camera();
  if (IsSkipped()) return;
  AravisDetector cam(camera());
  cam.configure(settings(128, 96, drivers::PixelFormat::Mono8, drivers::TriggerMode::Software));
  EXPECT_EQ(cam.effective_trigger(), drivers::TriggerMode::Software);
  cam.start();
  EXPECT_THROW(cam.grab(milliseconds(300)), drivers::TimeoutError) << "no trigger, no frame";
  for (int i = 0; i < 5; ++i) {
    cam.trigger();
    const drivers::Frame f = cam.grab(milliseconds(3000));
    EXPECT_EQ(f.pixels.size(), 128u * 96u);
    EXPECT_EQ(test::pattern_problem(f), "");
  }
  EXPECT_THROW(cam.grab(milliseconds(300)), drivers::TimeoutError) << "one frame per trigger";
  // The profile's 8 buffers, all back in the camera's queue between triggers.
  EXPECT_EQ(cam.stream_buffers(), std::make_pair(8, 0));
  const auto st = cam.statistics();
  EXPECT_EQ(st.delivered, 5u);
  EXPECT_EQ(st.grab_timeouts, 2u);
  EXPECT_GT(st.stream.at("n_received_packets"), 0u);
  cam.stop();
}

TEST_F(AravisGv, Mono16FramesOverGigEVision) {
  start_camera();
  if (IsSkipped()) return;
  AravisDetector cam(camera());
  cam.configure(settings(256, 64, drivers::PixelFormat::Mono16, drivers::TriggerMode::Software));
  cam.start();
  for (int i = 0; i < 3; ++i) {
    cam.trigger();
    const drivers::Frame f = cam.grab(milliseconds(3000));
    EXPECT_EQ(f.format, drivers::PixelFormat::Mono16);
    EXPECT_EQ(f.pixels.size(), 256u * 64u * 2u);
    EXPECT_EQ(test::pattern_problem(f), "");
  }
  cam.stop();
}

TEST_F(AravisGv, ProfileTriggerOverridesThePlan) {
  start_camera();
  if (IsSkipped()) return;
  AravisDetector cam(camera("{address: 127.0.0.1}", "trigger: free-run\nframe_rate_hz: 100\n"));
  cam.configure(settings(64, 64, drivers::PixelFormat::Mono8, drivers::TriggerMode::Software));
  EXPECT_EQ(cam.effective_trigger(), drivers::TriggerMode::FreeRun);
  cam.start();
  for (int i = 0; i < 3; ++i) {
    cam.trigger();
    EXPECT_EQ(test::pattern_problem(cam.grab(milliseconds(3000))), "");
  }
  cam.stop();
}

TEST_F(AravisGv, LostPacketsAreCountedAndNoCorruptFrameIsDelivered) {
  start_camera(50);  // 5 % of stream packets lost
  if (IsSkipped()) return;
  AravisDetector cam(camera("{address: 127.0.0.1}",
                            "trigger: free-run\nframe_rate_hz: 200\n"
                            "gv: {packet_resend: false, packet_size: 1500, frame_retention_ms: 50}\n"));
  // 256 x 64 = 16 kB, about 12 packets a frame: most frames lose one.
  cam.configure(settings(256, 64, drivers::PixelFormat::Mono8, drivers::TriggerMode::FreeRun));
  cam.start();
  int delivered = 0;
  for (int i = 0; i < 15; ++i) {
    try {
      const drivers::Frame f = cam.grab(milliseconds(2000));
      ++delivered;
      EXPECT_EQ(f.pixels.size(), 256u * 64u);
      EXPECT_EQ(test::pattern_problem(f), "") << "frame " << f.meta.sequence;
    } catch (const drivers::TimeoutError&) {
    }
  }
  const auto st = cam.statistics();
  cam.stop();
  const drivers::DetectorCounters counters = cam.counters();
  EXPECT_EQ(counters.frames.at("delivered"), static_cast<std::uint64_t>(delivered));
  EXPECT_EQ(counters.frames.at("missing_packets"), st.missing_packets);
  EXPECT_GT(counters.stream.at("n_missing_packets"), 0u) << "the report gets Aravis's packet losses";
  EXPECT_TRUE(counters.stream.count("n_resent_packets"));
  EXPECT_EQ(cam.identity().connection, "GigE Vision 127.0.0.1");
  EXPECT_GT(delivered, 0);
  EXPECT_EQ(st.delivered, static_cast<std::uint64_t>(delivered));
  EXPECT_GT(st.missing_packets + st.timeout, 0u) << "losses were counted";
  EXPECT_GT(st.stream.at("n_missing_packets"), 0u) << "Aravis saw them too";
}

TEST_F(AravisGv, NoCameraAtTheAddress) {
  if (!test::in_private_netns()) GTEST_SKIP() << test::netns_problem();
  try {
    AravisDetector cam(camera("{address: 127.0.0.1}"));
    FAIL() << "opened a camera that is not there";
  } catch (const drivers::DeviceError& e) {
    EXPECT_THAT(e.command(), HasSubstr("open address 127.0.0.1"));
  }
}
