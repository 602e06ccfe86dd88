// `pinhole scan` and `pinhole devices` with the Thorlabs APT stage driver: the
// pinhole binary's libusb talks to the FTDI + APT device model that this test
// process serves through libumockdev (the child inherits the preload and the
// testbed). The camera is Aravis's in-process Fake.
#include <cmath>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ftdi_apt_model.hpp"
#include "run_command.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;
const std::string kChecker = std::string(DRIVERS_IT_DIR) + "/check_camera_stack.py";
constexpr double kCountsPerUm = 34.304;

std::string profile() {
  return "name: apt-fake-camera\n"
         "pixel_um: 0.2\n"
         "simulation:\n"
         "  seed: 1\n  realtime: false\n"
         "  dyes: " + kSource + "/config/dyes.yaml\n"
         "  specimen: " + kSource + "/config/specimens/bead.yaml\n"
         "  objective: {na: 1.4, immersion_index: 1.518, sample_index: 1.518, coverslip_z_um: 0}\n"
         "  pinhole_au: 1.0\n  pixel_um: 0.2\n  field_px: [64, 48]\n  faults: []\n"
         "stage:\n  driver: thorlabs-apt\n  name: focus\n  serial: \"83000001\"\n"
         "  counts_per_um: 34.304\n  travel_um: [0, 100]\n  home_on_open: true\n"
         "  timeouts_ms: {reply: 500, move: 2000, home: 2000}\n  usb: {purge_dwell_ms: 0}\n"
         "detector:\n  driver: aravis\n  name: camera\n  fake_interface: true\n  device: {id: Fake_1}\n"
         "light_path:\n  driver: sim\n  name: lasers\n  laser_lines_nm: [488, 561]\n";
}

std::string plan(const std::string& hardware, int slices) {
  return "name: apt-scan\nhardware: " + hardware + "\ndyes: " + kSource + "/config/dyes.yaml\n"
         "stack: {start_um: 10.0, step_um: 0.5, slices: " + std::to_string(slices) +
         ", settle: {time_ms: 1, tolerance_um: 0.02, timeout_ms: 500}}\n"
         "detector: {format: mono8, roi: {width: 64, height: 48}, frame_timeout_ms: 3000}\n"
         "channels:\n  - name: green\n    dye: CMFDA\n    laser_power_pct: 10\n    gain: 0\n"
         "    exposure_us: 10000\n    measure: {iso: 100}\n";
}

class AptCli : public ::testing::Test {
 protected:
  pinhole::test::UsbTestbed bed_;
  pinhole::test::TempDir dir_;
};

}  // namespace

TEST_F(AptCli, ScanWithTheAptStageAndAnAravisCamera) {
  pinhole::test::FtdiAptDevice device(bed_, 2, {});
  const auto hardware = dir_.write("rig.yaml", profile());
  const auto plan_file = dir_.write("apt-scan.yaml", plan(hardware.string(), 8));
  const auto run = run_command(kPinhole + " scan " + plan_file.string() + " -q --out " + (dir_.path() / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const json report = json::parse(pinhole::test::read_text(dir_.path() / "out" / "apt-scan.report.json"));
  EXPECT_EQ(report["scan"]["state"], "completed");
  EXPECT_EQ(report["scan"]["frames_acquired"], 8);
  // The controller was homed, then sent one absolute move per slice, in counts.
  EXPECT_THAT(device.apt_commands(), ::testing::Contains(0x0443));
  std::vector<std::int32_t> expected;
  for (int i = 0; i < 8; ++i) expected.push_back(static_cast<std::int32_t>(std::lround((10.0 + 0.5 * i) * kCountsPerUm)));
  EXPECT_EQ(device.move_targets(), expected);
  // z in the OME-TIFF is the encoder read-back, not the plan.
  const auto check = run_command("/usr/bin/python3 " + kChecker + " " + (dir_.path() / "out" / "apt-scan.ome.tif").string());
  ASSERT_EQ(check.exit_code, 0) << check.err;
  const json stack = json::parse(check.out);
  ASSERT_EQ(stack["position_z"].size(), 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(stack["position_z"][i].get<double>(), expected[static_cast<std::size_t>(i)] / kCountsPerUm, 1e-4);
    EXPECT_FALSE(stack["pattern_base"][i].is_null()) << "plane " << i;
  }
}

TEST_F(AptCli, UnplugMidScanFailsWithTheStageAndCommandNamed) {
  pinhole::test::AptModelBehaviour b;
  b.unplug_on_move = 4;
  pinhole::test::FtdiAptDevice device(bed_, 2, b);
  const auto hardware = dir_.write("rig.yaml", profile());
  const auto plan_file = dir_.write("apt-scan.yaml", plan(hardware.string(), 8));
  const auto run = run_command(kPinhole + " scan " + plan_file.string() + " -q --out " + (dir_.path() / "out").string());
  EXPECT_NE(run.exit_code, 0);
  const std::string all = run.out + run.err;
  EXPECT_THAT(all, HasSubstr("focus"));
  EXPECT_THAT(all, HasSubstr("MOT_MOVE_ABSOLUTE to 11.5000 um"));
  EXPECT_THAT(all, HasSubstr("unplugged"));
}

TEST_F(AptCli, DevicesListsTheController) {
  pinhole::test::FtdiAptDevice device(bed_, 2, {});
  const auto run = run_command(kPinhole + " devices --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json list = json::parse(run.out);
  bool found = false;
  for (const auto& d : list) {
    if (d["driver"] == "thorlabs-apt") {
      found = true;
      EXPECT_EQ(d["serial"], "83000001");
      EXPECT_EQ(d["kind"], "stage");
      EXPECT_THAT(d["profile"].get<std::string>(), HasSubstr("serial: \"83000001\""));
    }
  }
  EXPECT_TRUE(found) << run.out;
}
