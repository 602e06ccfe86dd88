// The V4L2 detector through its syscall seam against a device model.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "fake_v4l2_device.hpp"
#include "temp_file.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/device_error.hpp"
#include "pinhole/drivers/v4l2/v4l2_detector.hpp"

using namespace pinhole;
using drivers::v4l2::V4l2Config;
using drivers::v4l2::V4l2Detector;
using test::FakeV4l2Device;
using ::testing::HasSubstr;
using std::chrono::milliseconds;

namespace {

drivers::DetectorSettings settings(std::uint32_t w, std::uint32_t h,
                                   drivers::PixelFormat f = drivers::PixelFormat::Mono8) {
  drivers::DetectorSettings s;
  s.roi = {0, 0, w, h};
  s.format = f;
  s.exposure_us = 5000;
  s.gain = 3;
  s.trigger = drivers::TriggerMode::FreeRun;
  return s;
}

V4l2Config config() {
  V4l2Config c;
  c.name = "webcam";
  return c;
}

std::string device_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const drivers::DeviceError& e) {
    return e.command() + " | " + e.reply();
  }
  return "no error";
}

}  // namespace

TEST(V4l2, QueriesCapabilitiesAndControls) {
  auto dev = std::make_shared<FakeV4l2Device>();
  V4l2Detector cam(config(), dev);
  EXPECT_EQ(cam.card(), "Fake V4L2 camera");
  EXPECT_EQ(cam.bus_info(), "platform:fake");
  EXPECT_TRUE(cam.has_exposure_control());
  EXPECT_TRUE(cam.has_gain_control());
  EXPECT_TRUE(dev->open_now);
}

TEST(V4l2, RefusesANodeThatCannotCapture) {
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->capture = false;
  EXPECT_THAT(device_error([&] { V4l2Detector cam(config(), dev); }), HasSubstr("not a streaming capture device"));
  EXPECT_FALSE(dev->open_now) << "closed again";
  auto c = config();
  c.device = "/dev/video7";
  EXPECT_THAT(device_error([&] { V4l2Detector cam(c, dev); }), HasSubstr("open /dev/video7"));
}

TEST(V4l2, NegotiatesGreyAndY16AndSetsControls) {
  auto dev = std::make_shared<FakeV4l2Device>();
  V4l2Detector cam(config(), dev);
  cam.configure(settings(320, 240));
  EXPECT_EQ(dev->control_values[V4L2_CID_EXPOSURE_ABSOLUTE], 50);  // 5000 us in 100 us units
  EXPECT_EQ(dev->control_values[V4L2_CID_GAIN], 3);
  cam.configure(settings(160, 120, drivers::PixelFormat::Mono16));
  cam.start();
  const drivers::Frame f = cam.grab(milliseconds(100));
  EXPECT_EQ(f.format, drivers::PixelFormat::Mono16);
  EXPECT_EQ(f.pixels.size(), 160u * 120u * 2u);
  EXPECT_EQ(f.value(7, 3), FakeV4l2Device::y16(7, 3, static_cast<std::uint32_t>(f.meta.sequence)));
}

TEST(V4l2, AnUnsupportedFormatIsADeviceError) {
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->formats = {V4L2_PIX_FMT_YUYV};
  V4l2Detector cam(config(), dev);
  EXPECT_THAT(device_error([&] { cam.configure(settings(320, 240)); }),
              HasSubstr("VIDIOC_S_FMT GREY 320x240 | format not offered (device has YUYV)"));
  EXPECT_THROW(cam.start(), drivers::DeviceError);
}

TEST(V4l2, ASizeTheDeviceChangesIsADeviceError) {
  auto dev = std::make_shared<FakeV4l2Device>();
  V4l2Detector cam(config(), dev);
  EXPECT_THAT(device_error([&] { cam.configure(settings(1024, 768)); }), HasSubstr("device chose GREY 640x480"));
  auto s = settings(64, 64);
  s.roi.x = 4;
  EXPECT_THAT(device_error([&] { cam.configure(s); }), HasSubstr("ROI offset must be 0"));
  s = settings(64, 64);
  s.gain = 500;
  EXPECT_THAT(device_error([&] { cam.configure(s); }), HasSubstr("outside [0, 100]"));
}

TEST(V4l2, Streams100FramesWithPaddedRows) {
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->stride_align = 64;  // 100-pixel rows padded to 128 bytes
  V4l2Detector cam(config(), dev);
  cam.configure(settings(100, 50));
  cam.start();
  std::int64_t last = -1;
  for (int i = 0; i < 100; ++i) {
    const drivers::Frame f = cam.grab(milliseconds(100));
    ASSERT_EQ(f.pixels.size(), 100u * 50u);
    EXPECT_GT(static_cast<std::int64_t>(f.meta.sequence), last);
    last = static_cast<std::int64_t>(f.meta.sequence);
    const auto seq = static_cast<std::uint32_t>(f.meta.sequence);
    ASSERT_EQ(f.value(99, 49), FakeV4l2Device::grey(99, 49, seq));
    ASSERT_EQ(f.value(0, 1), FakeV4l2Device::grey(0, 1, seq));
  }
  EXPECT_EQ(cam.statistics().delivered, 100u);
}

TEST(V4l2, ADeviceThatStopsDeliveringTimesOut) {
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->frames_before_stall = 5;
  V4l2Detector cam(config(), dev);
  cam.configure(settings(64, 48));
  cam.start();
  for (int i = 0; i < 5; ++i) cam.grab(milliseconds(50));
  try {
    cam.grab(milliseconds(50));
    FAIL() << "a sixth frame";
  } catch (const drivers::TimeoutError& e) {
    EXPECT_EQ(e.command(), "grab");
    EXPECT_THAT(e.reply(), HasSubstr("poll timed out"));
  }
  EXPECT_EQ(cam.statistics().grab_timeouts, 1u);
}

TEST(V4l2, ShortAndErrorFramesNeverReachTheCaller) {
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->short_every = 3;
  dev->error_every = 5;
  V4l2Detector cam(config(), dev);
  cam.configure(settings(64, 48));
  cam.start();
  for (int i = 0; i < 20; ++i) {
    const drivers::Frame f = cam.grab(milliseconds(50));
    const auto n = f.meta.sequence + 1;  // the model counts from 1 for its every-Nth rules
    EXPECT_NE(n % 3, 0u) << "short frame delivered";
    EXPECT_NE(n % 5, 0u) << "error frame delivered";
    EXPECT_EQ(f.pixels.size(), 64u * 48u);
  }
  EXPECT_GT(cam.statistics().short_frames, 0u);
  EXPECT_GT(cam.statistics().error_frames, 0u);
}

TEST(V4l2, TriggerDropsFramesCapturedBeforeIt) {
  auto dev = std::make_shared<FakeV4l2Device>();
  V4l2Detector cam(config(), dev);
  cam.configure(settings(64, 48));
  cam.start();
  const auto first = cam.grab(milliseconds(50)).meta.sequence;
  cam.trigger();
  EXPECT_GT(cam.statistics().stale, 0u);
  EXPECT_GT(cam.grab(milliseconds(50)).meta.sequence, first + 1);
}

TEST(V4l2, StopUnmapsAndFreesAndRestarts) {
  auto dev = std::make_shared<FakeV4l2Device>();
  {
    V4l2Detector cam(config(), dev);
    cam.configure(settings(64, 48));
    cam.start();
    cam.grab(milliseconds(50));
    EXPECT_THROW(cam.configure(settings(32, 32)), drivers::DeviceError) << "while streaming";
    cam.stop();
    EXPECT_EQ(dev->munmaps, 4);
    EXPECT_EQ(dev->reqbufs_zero, 1);
    cam.configure(settings(32, 32));
    cam.start();
    EXPECT_EQ(cam.grab(milliseconds(50)).pixels.size(), 32u * 32u);
  }
  EXPECT_EQ(dev->streamons, 2);
  EXPECT_EQ(dev->munmaps, 8) << "destructor stopped and unmapped";
  EXPECT_FALSE(dev->open_now);
}

TEST(V4l2, WithoutControlsGainMustBeZero) {
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->controls = false;
  V4l2Detector cam(config(), dev);
  EXPECT_FALSE(cam.has_exposure_control());
  EXPECT_THAT(device_error([&] { cam.configure(settings(64, 48)); }), HasSubstr("no gain control"));
  auto s = settings(64, 48);
  s.gain = 0;
  EXPECT_NO_THROW(cam.configure(s));
}

TEST(V4l2, AnOffsetIsRefusedNotIgnored) {
  auto dev = std::make_shared<FakeV4l2Device>();
  V4l2Detector cam(config(), dev);
  auto s = settings(64, 48);
  s.offset = 8;
  EXPECT_THAT(device_error([&] { cam.configure(s); }), HasSubstr("offset 8 | V4L2 devices take no black-level offset"));
  s.offset = 0;
  EXPECT_NO_THROW(cam.configure(s));
}

TEST(V4l2Config, StrictProfileErrors) {
  auto message = [](const std::string& body) {
    try {
      V4l2Config::from_config(drivers::ConfigNode::parse("driver: v4l2\n" + body, "cam.yaml"));
    } catch (const drivers::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("device: /dev/video2\nbuffers: 6\n"), "no error");
  EXPECT_THAT(message("device: video0\n"), HasSubstr("absolute path"));
  EXPECT_THAT(message("buffers: 1\n"), HasSubstr("cam.yaml:2"));
  EXPECT_THAT(message("fps: 30\n"), HasSubstr("fps"));
}

TEST(V4l2, IdentityIsWhatQuerycapTells) {
  auto dev = std::make_shared<FakeV4l2Device>();
  V4l2Detector cam(config(), dev);
  const drivers::DeviceIdentity id = cam.identity();
  EXPECT_EQ(id.model, "Fake V4L2 camera");
  EXPECT_EQ(id.connection, "/dev/video0 (platform:fake, driver fakev4l2 6.1.0)");
  EXPECT_EQ(id.vendor, "") << "V4L2 has no vendor field, and this node has no sysfs entry";
  EXPECT_EQ(id.serial, "");
}

namespace {

// A sysfs tree as the kernel lays it out for a UVC camera: the node's number
// links to video4linux/videoN under the USB interface, under the USB device
// that has the ids and strings.
struct UsbCameraSysfs {
  test::TempDir dir;
  std::filesystem::path usb_device;
  explicit UsbCameraSysfs(unsigned minor, bool strings = true) {
    const std::string device = "devices/pci0000:00/0000:00:14.0/usb1/1-3";
    const std::string node = device + "/1-3:1.0/video4linux/video" + std::to_string(minor);
    usb_device = dir.path() / device;
    dir.write(device + "/idVendor", "046d\n");
    dir.write(device + "/idProduct", "0825\n");
    dir.write(device + "/bcdDevice", "0012\n");
    if (strings) {
      dir.write(device + "/manufacturer", "Logitech, Inc.\n");
      dir.write(device + "/product", "Webcam C270\n");
      dir.write(device + "/serial", "A1B2C3D4\n");
    }
    dir.write(device + "/1-3:1.0/bInterfaceClass", "0e\n");
    dir.write(node + "/dev", "81:" + std::to_string(minor) + "\n");
    dir.write(node + "/name", "Webcam C270\n");
    std::filesystem::create_directories(dir.path() / "dev/char");
    std::filesystem::create_symlink("../../" + node, dir.path() / ("dev/char/81:" + std::to_string(minor)));
  }
  std::string root() const { return dir.path().string(); }
};

}  // namespace

TEST(V4l2, VendorSerialAndReleaseComeFromTheUsbParentInSysfs) {
  UsbCameraSysfs sysfs(2);
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->minor = 2;
  dev->sysfs = sysfs.root();
  V4l2Detector cam(config(), dev);
  EXPECT_EQ(cam.usb().vendor_id, "046d");
  EXPECT_EQ(cam.usb().product_id, "0825");
  EXPECT_EQ(cam.usb().product, "Webcam C270");
  EXPECT_EQ(std::filesystem::path(cam.usb().sysfs_path), sysfs.usb_device);
  const drivers::DeviceIdentity id = cam.identity();
  EXPECT_EQ(id.vendor, "Logitech, Inc.");
  EXPECT_EQ(id.model, "Fake V4L2 camera") << "the card, as QUERYCAP names it";
  EXPECT_EQ(id.serial, "A1B2C3D4");
  EXPECT_EQ(id.firmware, "0.12") << "bcdDevice 0012";
  EXPECT_EQ(id.connection, "/dev/video0 (platform:fake, driver fakev4l2 6.1.0), USB 046d:0825");
  // Every frame names the camera it came from.
  cam.configure(settings(32, 16));
  cam.start();
  const drivers::Frame f = cam.grab(milliseconds(50));
  EXPECT_EQ(f.meta.detector.driver, "v4l2");
  EXPECT_EQ(f.meta.detector.name, "webcam");
  EXPECT_EQ(f.meta.detector.identity, id);
}

TEST(V4l2, AUsbCameraWithoutStringsIsNamedByItsVendorId) {
  UsbCameraSysfs sysfs(0, false);
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->sysfs = sysfs.root();
  V4l2Detector cam(config(), dev);
  EXPECT_EQ(cam.identity().vendor, "USB vendor 046d");
  EXPECT_EQ(cam.identity().serial, "");
  EXPECT_EQ(cam.identity().firmware, "0.12");
}

TEST(V4l2, ANodeOfAnotherNumberOrWithoutAUsbParentHasNoVendor) {
  UsbCameraSysfs sysfs(1);
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->sysfs = sysfs.root();  // the tree has 81:1; the node is 81:0
  EXPECT_EQ(V4l2Detector(config(), dev).identity().vendor, "");
  // A platform device: sysfs has the node but nothing above it has USB ids.
  test::TempDir platform;
  platform.write("devices/platform/fakev4l2/video4linux/video0/dev", "81:0\n");
  std::filesystem::create_directories(platform.path() / "dev/char");
  std::filesystem::create_symlink("../../devices/platform/fakev4l2/video4linux/video0", platform.path() / "dev/char/81:0");
  dev->sysfs = platform.path().string();
  V4l2Detector cam(config(), dev);
  EXPECT_FALSE(cam.usb().found());
  EXPECT_EQ(cam.identity().connection, "/dev/video0 (platform:fake, driver fakev4l2 6.1.0)");
}

TEST(V4l2, ClosesAndReopensTheNode) {
  auto dev = std::make_shared<FakeV4l2Device>();
  for (int round = 0; round < 2; ++round) {
    V4l2Detector cam(config(), dev);
    EXPECT_TRUE(dev->open_now);
    cam.configure(settings(32, 16, round == 0 ? drivers::PixelFormat::Mono8 : drivers::PixelFormat::Mono16));
    cam.start();
    EXPECT_EQ(cam.grab(milliseconds(50)).pixels.size(), 32u * 16u * (round + 1));
  }
  EXPECT_FALSE(dev->open_now) << "closed by the destructor";
  EXPECT_EQ(dev->streamons, 2);
}

TEST(V4l2, CountersAddUpOverAcquisitionsAndCountEachDrop) {
  auto dev = std::make_shared<FakeV4l2Device>();
  dev->short_every = 4;
  V4l2Detector cam(config(), dev);
  cam.configure(settings(64, 48));
  cam.start();
  for (int i = 0; i < 6; ++i) cam.grab(milliseconds(50));
  EXPECT_EQ(cam.counters().frames.at("delivered"), 6u) << "the running acquisition counts";
  cam.stop();
  EXPECT_EQ(cam.counters().frames.at("delivered"), 6u) << "stopping does not count it twice";
  cam.start();
  for (int i = 0; i < 3; ++i) cam.grab(milliseconds(50));
  cam.trigger();
  cam.stop();
  const drivers::DetectorCounters c = cam.counters();
  EXPECT_EQ(c.frames.at("delivered"), 9u);
  EXPECT_EQ(cam.statistics().delivered, 3u) << "statistics() is the last acquisition only";
  EXPECT_GT(c.frames.at("short_frames"), 0u);
  EXPECT_LE(c.frames.at("short_frames"), dev->short_frames_made());
  EXPECT_EQ(c.frames.at("stale"), cam.statistics().stale);
  EXPECT_TRUE(c.stream.empty());
}
