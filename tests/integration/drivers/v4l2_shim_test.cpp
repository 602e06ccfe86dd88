// Black-box V4L2: real programs against a fake /dev/video0 served by the preload
// shim (tests/unit/drivers/v4l2/fake_v4l2_preload.cpp, the unit tests' device
// model behind the real open/ioctl/mmap/poll/close). v4l2-ctl also stats the
// node and reads its sysfs entry, so it runs under umockdev with video0.umockdev;
// the pinhole binary only opens the node, so the shim alone serves it.
#include <cstdio>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "camera_scan_cli.hpp"
#include "fake_v4l2_device.hpp"
#include "ome_instrument_check.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kShim = FAKE_V4L2_SHIM;
const std::string kUmockdevFile = std::string(DRIVERS_IT_DIR) + "/video0.umockdev";
// The same node as a UVC camera's: under a USB interface of a USB device with ids and strings.
const std::string kUsbUmockdevFile = std::string(DRIVERS_IT_DIR) + "/video0-usb.umockdev";

// The sanitizer runtime must come first in LD_PRELOAD unless told otherwise;
// the shim is ahead of it in the ASan tree.
std::string asan_options() {
  const char* asan = std::getenv("ASAN_OPTIONS");
  return "ASAN_OPTIONS=verify_asan_link_order=0" + (asan && *asan ? std::string(":") + asan : "");
}

// Environment for a child with the shim first in LD_PRELOAD.
std::string shim_env(const std::string& knobs = "") {
  return "env LD_PRELOAD=" + kShim + " " + asan_options() + (knobs.empty() ? "" : " " + knobs);
}

// `command` inside umockdev's testbed (/dev/video0 and its sysfs entry), with
// the shim ahead of umockdev's own preload library.
// The prefix that runs a command inside the testbed `device_file` describes.
std::string testbed_prefix(const std::string& knobs = "", const std::string& device_file = kUmockdevFile) {
  return "umockdev-run -d " + device_file + " -- sh -c '" + knobs + " LD_PRELOAD=" + kShim + ":$LD_PRELOAD " +
         asan_options() + " exec \"$@\"' sh";
}

pinhole::test::CommandResult in_testbed(const std::string& command, const std::string& knobs = "",
                                        const std::string& device_file = kUmockdevFile) {
  return run_command(testbed_prefix(knobs, device_file) + " " + command);
}

pinhole::test::CommandResult v4l2_ctl(const std::string& args) { return in_testbed("v4l2-ctl -d /dev/video0 " + args); }

pinhole::test::CameraPlan v4l2_plan(const std::string& format, int slices) {
  pinhole::test::CameraPlan p;
  p.name = "v4l2-scan";
  p.hardware = pinhole::test::kSourceDir + "/config/hardware/v4l2-sim-stage.yaml";
  p.format = format;
  p.slices = slices;
  return p;
}

void expect_intact_planes(const pinhole::test::CameraScanOutput& r, int slices, const std::string& dtype) {
  ASSERT_EQ(r.run.exit_code, 0) << r.run.out << r.run.err;
  ASSERT_TRUE(r.report.is_object());
  EXPECT_EQ(r.report["scan"]["state"], "completed");
  EXPECT_EQ(r.report["scan"]["frames_acquired"], slices);
  EXPECT_FALSE(r.report["objects"].empty()) << "the measurer saw the model's ramps above iso 100";
  ASSERT_TRUE(r.stack.is_object()) << "tifffile could not read the stack";
  EXPECT_EQ(r.stack["dtype"], dtype);
  EXPECT_EQ(r.stack["shape"].back(), 64);
  ASSERT_EQ(r.stack["pattern_base"].size(), static_cast<std::size_t>(slices));
  std::vector<int> sequence;
  for (std::size_t i = 0; i < r.stack["pattern_base"].size(); ++i) {
    ASSERT_FALSE(r.stack["pattern_base"][i].is_null()) << "plane " << i << " is not an intact frame of the model";
    sequence.push_back(r.stack["pattern_base"][i].get<int>());
  }
  // Each slice takes a frame captured after its trigger: frame numbers only grow.
  for (std::size_t i = 1; i < sequence.size(); ++i) EXPECT_GT(sequence[i], sequence[i - 1]) << "plane " << i;
  for (int i = 0; i < slices; ++i) EXPECT_NEAR(r.stack["position_z"][i].get<double>(), 1.0 + 0.5 * i, 0.02);
  // The report names the camera as QUERYCAP did, counts its frames, and has no
  // simulated truth: the images are the camera's.
  const json& camera = r.report["devices"]["detector"];
  EXPECT_EQ(camera["driver"], "v4l2");
  EXPECT_EQ(camera["model"], "Fake V4L2 camera");
  EXPECT_EQ(camera["connection"], "/dev/video0 (platform:fake, driver fakev4l2 6.1.0)");
  EXPECT_EQ(camera["frames"]["delivered"], slices);
  EXPECT_GT(camera["frames"]["stale"].get<int>(), 0) << "each slice dropped the frames taken before its trigger";
  EXPECT_FALSE(r.report.contains("truth"));
  EXPECT_FALSE(r.report.contains("error_pct"));
}

}  // namespace

TEST(V4l2Ctl, AllShowsTheModelsDriverCardAndFormat) {
  const auto run = v4l2_ctl("--all");
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("Driver name      : fakev4l2"));
  EXPECT_THAT(run.out, HasSubstr("Card type        : Fake V4L2 camera"));
  EXPECT_THAT(run.out, HasSubstr("Bus info         : platform:fake"));
  EXPECT_THAT(run.out, HasSubstr("Width/Height      : 640/480"));
  EXPECT_THAT(run.out, HasSubstr("Pixel Format      : 'GREY' (8-bit Greyscale)"));
  EXPECT_THAT(run.out, HasSubstr("exposure_time_absolute"));
  EXPECT_THAT(run.out, HasSubstr("gain 0x00980913 (int)    : min=0 max=100"));
}

TEST(V4l2Ctl, ListsFormatsAndSetsY16) {
  const auto formats = v4l2_ctl("--list-formats-ext");
  ASSERT_EQ(formats.exit_code, 0) << formats.err;
  EXPECT_THAT(formats.out, HasSubstr("'GREY' (8-bit Greyscale)"));
  EXPECT_THAT(formats.out, HasSubstr("'Y16 ' (16-bit Greyscale)"));
  EXPECT_THAT(formats.out, HasSubstr("Stepwise 16x16 - 640x480"));
  const auto set = v4l2_ctl("--set-fmt-video=width=320,height=240,pixelformat='Y16 ' --get-fmt-video");
  ASSERT_EQ(set.exit_code, 0) << set.out << set.err;
  EXPECT_THAT(set.out, HasSubstr("Width/Height      : 320/240"));
  EXPECT_THAT(set.out, HasSubstr("Bytes per Line    : 640"));
}

TEST(V4l2Ctl, Streams100FramesThroughMmap) {
  pinhole::test::TempDir dir;
  const auto raw = dir.path() / "frames.raw";
  const auto run = v4l2_ctl("--stream-mmap --stream-count=100 --stream-to=" + raw.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string bytes = pinhole::test::read_text(raw);
  constexpr std::size_t kFrame = 640 * 480;
  ASSERT_EQ(bytes.size(), 100 * kFrame);
  for (std::uint32_t n : {0u, 57u, 99u}) {
    for (std::uint32_t y : {0u, 239u, 479u}) {
      const std::uint32_t x = 3 * y % 640;
      EXPECT_EQ(static_cast<std::uint8_t>(bytes[n * kFrame + y * 640 + x]),
                pinhole::test::FakeV4l2Device::grey(x, y, n)) << "frame " << n << " (" << x << ", " << y << ")";
    }
  }
}

TEST(V4l2Scan, GreyFramesWithTheSimulatedStage) {
  pinhole::test::TempDir dir;
  const auto r = pinhole::test::run_camera_scan(dir, v4l2_plan("mono8", 10), shim_env(), "fakev4l2");
  expect_intact_planes(r, 10, "uint8");
}

TEST(V4l2Scan, Y16FramesWithTheSimulatedStage) {
  pinhole::test::TempDir dir;
  const auto r = pinhole::test::run_camera_scan(dir, v4l2_plan("mono16", 6), shim_env(), "fakev4l2");
  expect_intact_planes(r, 6, "uint16");
}

TEST(V4l2Scan, ADeviceThatStopsDeliveringFailsWithThePollTimeout) {
  pinhole::test::TempDir dir;
  auto plan = v4l2_plan("mono8", 8);
  plan.frame_timeout_ms = 200;
  const auto r = pinhole::test::run_camera_scan(dir, plan, shim_env("PINHOLE_FAKE_V4L2_STALL_AFTER=3"), "fakev4l2");
  EXPECT_NE(r.run.exit_code, 0);
  const std::string all = r.run.out + r.run.err;
  EXPECT_THAT(all, HasSubstr("camera"));
  EXPECT_THAT(all, HasSubstr("poll timed out"));
}

TEST(V4l2Scan, AnUnsupportedFormatFailsWithTheDevicesFormatsNamed) {
  pinhole::test::TempDir dir;
  const auto r = pinhole::test::run_camera_scan(dir, v4l2_plan("mono8", 3), shim_env("PINHOLE_FAKE_V4L2_FORMATS=YUYV"),
                                                "fakev4l2");
  EXPECT_NE(r.run.exit_code, 0);
  EXPECT_THAT(r.run.out + r.run.err, HasSubstr("VIDIOC_S_FMT GREY 64x48"));
  EXPECT_THAT(r.run.out + r.run.err, HasSubstr("format not offered (device has YUYV)"));
}

TEST(V4l2Devices, ListsTheNodeWithItsProfileLine) {
  const auto run = in_testbed(pinhole::test::kPinholeBin + " devices --json");
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const json d = pinhole::test::find_device(json::parse(run.out), "driver", "v4l2");
  ASSERT_FALSE(d.is_null()) << run.out;
  EXPECT_EQ(d["kind"], "detector");
  EXPECT_THAT(d["device"].get<std::string>(), HasSubstr("Fake V4L2 camera (/dev/video0, platform:fake)"));
  EXPECT_EQ(d["profile"], "driver: v4l2, device: /dev/video0");
  EXPECT_EQ(d["error"], "");
  // A node without a grey format is listed, with why it cannot be used.
  const auto yuyv = in_testbed(pinhole::test::kPinholeBin + " devices --json", "PINHOLE_FAKE_V4L2_FORMATS=YUYV");
  ASSERT_EQ(yuyv.exit_code, 0) << yuyv.err;
  EXPECT_EQ(pinhole::test::find_device(json::parse(yuyv.out), "driver", "v4l2")["error"],
            "offers no grey format (GREY, Y16)");
}

TEST(V4l2Ctl, AllWorksOnTheNodeOfAUsbCamera) {
  const auto run = in_testbed("v4l2-ctl -d /dev/video0 --all", "", kUsbUmockdevFile);
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("Card type        : Fake V4L2 camera"));
  EXPECT_THAT(run.out, HasSubstr("Pixel Format      : 'GREY' (8-bit Greyscale)"));
}

// Vendor, serial and release from the USB parent's sysfs attributes reach the
// report, every frame's metadata and the stack's OME Instrument.
TEST(V4l2Scan, AUsbCameraIsNamedFromSysfsInTheReportAndTheOmeInstrument) {
  pinhole::test::TempDir dir;
  auto plan = v4l2_plan("mono8", 6);
  plan.gain = 7;
  const auto r =
      pinhole::test::run_camera_scan(dir, plan, testbed_prefix("", kUsbUmockdevFile), "fakev4l2");
  ASSERT_EQ(r.run.exit_code, 0) << r.run.out << r.run.err;
  const json& camera = r.report["devices"]["detector"];
  EXPECT_EQ(camera["vendor"], "Pinhole Test Optics");
  EXPECT_EQ(camera["model"], "Fake V4L2 camera");
  EXPECT_EQ(camera["serial"], "PH-UVC-0042");
  EXPECT_EQ(camera["firmware"], "1.05") << "bcdDevice 0105";
  EXPECT_EQ(camera["connection"], "/dev/video0 (platform:fake, driver fakev4l2 6.1.0), USB 1bcf:28c4");
  const json seen = pinhole::test::expect_instrument_round_trip(pinhole::test::kPinholeBin,
                                                                dir.path() / "out" / (plan.name + ".ome.tif"),
                                                                r.report, dir.path());
  ASSERT_FALSE(seen.is_null());
  const json& detector = seen["detectors"][0];
  EXPECT_EQ(detector["Manufacturer"], "Pinhole Test Optics");
  EXPECT_EQ(detector["Model"], "Fake V4L2 camera");
  EXPECT_EQ(detector["SerialNumber"], "PH-UVC-0042");
  EXPECT_EQ(detector["annotation"]["driver"], "v4l2");
  EXPECT_EQ(detector["annotation"]["firmware"], "1.05");
  EXPECT_EQ(seen["images"][0]["channels"][0]["detector_settings"]["Gain"], 7);
  EXPECT_EQ(seen["stage"]["stage.driver"], "sim");
  EXPECT_TRUE(seen["objectives"].empty()) << "v4l2-sim-stage.yaml names no objective";
  EXPECT_TRUE(seen["images"][0]["objective_settings"].is_null());
}

TEST(V4l2Devices, ListsAUsbCameraWithItsVendorAndSerial) {
  const auto run = in_testbed(pinhole::test::kPinholeBin + " devices --json", "", kUsbUmockdevFile);
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const json d = pinhole::test::find_device(json::parse(run.out), "driver", "v4l2");
  ASSERT_FALSE(d.is_null()) << run.out;
  EXPECT_EQ(d["serial"], "PH-UVC-0042");
  EXPECT_EQ(d["device"], "Pinhole Test Optics Fake V4L2 camera (/dev/video0, platform:fake, USB 1bcf:28c4)");
  EXPECT_EQ(d["profile"], "driver: v4l2, device: /dev/video0");
}
