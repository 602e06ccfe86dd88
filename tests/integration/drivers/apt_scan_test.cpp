// `pinhole scan` and `pinhole devices` with the Thorlabs APT stage driver: the
// pinhole binary's libusb talks to the FTDI + APT device model that this test
// process serves through libumockdev (the child inherits the preload and the
// testbed). The camera is Aravis's in-process Fake.
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "camera_scan_cli.hpp"
#include "ftdi_apt_model.hpp"
#include "ome_instrument_check.hpp"

using nlohmann::json;
using pinhole::test::kPinholeBin;
using pinhole::test::kSourceDir;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

constexpr double kCountsPerUm = 34.304;

std::string profile() {
  return "name: apt-fake-camera\n"
         "pixel_um: 0.2\n"
         "objective: {manufacturer: Nikon, model: \"CFI Plan Apo Lambda 60X Oil\", serial: \"512345\",\n"
         "            magnification: 60, na: 1.4, immersion: oil, correction: PlanApo}\n"
         "simulation:\n"
         "  seed: 1\n  realtime: false\n"
         "  dyes: " + kSourceDir + "/config/dyes.yaml\n"
         "  specimen: " + kSourceDir + "/config/specimens/bead.yaml\n"
         "  objective: {na: 1.4, immersion_index: 1.518, sample_index: 1.518, coverslip_z_um: 0}\n"
         "  pinhole_au: 1.0\n  pixel_um: 0.2\n  field_px: [64, 48]\n  faults: []\n"
         "stage:\n  driver: thorlabs-apt\n  name: focus\n  serial: \"83000001\"\n"
         "  counts_per_um: 34.304\n  travel_um: [0, 100]\n  home_on_open: true\n"
         "  timeouts_ms: {reply: 500, move: 2000, home: 2000}\n  usb: {purge_dwell_ms: 0}\n"
         "detector:\n  driver: aravis\n  name: camera\n  fake_interface: true\n  device: {id: Fake_1}\n"
         "light_path:\n  driver: sim\n  name: lasers\n  laser_lines_nm: [488, 561]\n";
}

pinhole::test::CameraPlan plan(const std::string& hardware, int slices) {
  pinhole::test::CameraPlan p;
  p.name = "apt-scan";
  p.hardware = hardware;
  p.slices = slices;
  p.start_um = 10.0;
  p.settle = "{time_ms: 1, tolerance_um: 0.02, timeout_ms: 500}";
  return p;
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
  const auto r = pinhole::test::run_camera_scan(dir_, plan(hardware.string(), 8));
  ASSERT_EQ(r.run.exit_code, 0) << r.run.out << r.run.err;
  EXPECT_EQ(r.report["scan"]["state"], "completed");
  EXPECT_EQ(r.report["scan"]["frames_acquired"], 8);
  // The controller was homed, then sent one absolute move per slice, in counts.
  EXPECT_THAT(device.apt_commands(), ::testing::Contains(0x0443));
  std::vector<std::int32_t> expected;
  for (int i = 0; i < 8; ++i) expected.push_back(static_cast<std::int32_t>(std::lround((10.0 + 0.5 * i) * kCountsPerUm)));
  EXPECT_EQ(device.move_targets(), expected);
  // z in the OME-TIFF is the encoder read-back, not the plan.
  ASSERT_TRUE(r.stack.is_object()) << "tifffile could not read the stack";
  ASSERT_EQ(r.stack["position_z"].size(), 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(r.stack["position_z"][i].get<double>(), expected[static_cast<std::size_t>(i)] / kCountsPerUm, 1e-4);
    EXPECT_FALSE(r.stack["pattern_base"][i].is_null()) << "plane " << i;
  }
  // The report names the controller as it identified itself (USB strings, HW_GET_INFO).
  const json& stage = r.report["devices"]["stage"];
  EXPECT_EQ(stage["driver"], "thorlabs-apt");
  EXPECT_EQ(stage["vendor"], "Thorlabs");
  EXPECT_EQ(stage["model"], "TDC001");
  EXPECT_EQ(stage["serial"], "83000001");
  EXPECT_EQ(stage["firmware"], "1.0.3");
  EXPECT_THAT(stage["connection"].get<std::string>(), HasSubstr("(0403:faf0)"));
  // And the lens, as the profile describes it (the same as the OME Objective below).
  const json& lens = r.report["devices"]["objective"];
  EXPECT_EQ(lens["manufacturer"], "Nikon");
  EXPECT_EQ(lens["model"], "CFI Plan Apo Lambda 60X Oil");
  EXPECT_EQ(lens["serial"], "512345");
  EXPECT_EQ(lens["magnification"], 60);
  EXPECT_EQ(lens["na"], 1.4);
  EXPECT_EQ(lens["correction"], "PlanApo");
  EXPECT_FALSE(lens["immersion"].get<std::string>().empty());
  EXPECT_FALSE(r.report.contains("truth")) << "a camera's images have no simulated truth";
  // The stack's OME Instrument: the camera as its Detector, the controller in
  // the Instrument's annotation, the profile's objective as its Objective.
  const json seen = pinhole::test::expect_instrument_round_trip(kPinholeBin, dir_.path() / "out/apt-scan.ome.tif",
                                                                r.report, dir_.path());
  ASSERT_FALSE(seen.is_null());
  EXPECT_EQ(seen["detectors"][0]["Manufacturer"], "Aravis");
  EXPECT_EQ(seen["stage"]["stage.driver"], "thorlabs-apt");
  EXPECT_EQ(seen["stage"]["stage.name"], "focus");
  EXPECT_EQ(seen["stage"]["stage.vendor"], "Thorlabs");
  EXPECT_EQ(seen["stage"]["stage.model"], "TDC001");
  EXPECT_EQ(seen["stage"]["stage.serial"], "83000001");
  EXPECT_EQ(seen["stage"]["stage.firmware"], "1.0.3");
  EXPECT_THAT(seen["stage"]["stage.connection"].get<std::string>(), HasSubstr("(0403:faf0)"));
  ASSERT_EQ(seen["objectives"].size(), 1u);
  const json& objective = seen["objectives"][0];
  EXPECT_EQ(objective["Manufacturer"], "Nikon");
  EXPECT_EQ(objective["Model"], "CFI Plan Apo Lambda 60X Oil");
  EXPECT_EQ(objective["SerialNumber"], 512345) << "xml2dict reads numbers as numbers";
  EXPECT_EQ(objective["NominalMagnification"], 60);
  EXPECT_EQ(objective["LensNA"], 1.4);
  EXPECT_EQ(objective["Immersion"], "Oil");
  EXPECT_EQ(objective["Correction"], "PlanApo");
  EXPECT_EQ(seen["images"][0]["objective_settings"], objective["ID"]);
}

TEST_F(AptCli, UnplugMidScanFailsWithTheStageAndCommandNamed) {
  pinhole::test::AptModelBehaviour b;
  b.unplug_on_move = 4;
  pinhole::test::FtdiAptDevice device(bed_, 2, b);
  const auto hardware = dir_.write("rig.yaml", profile());
  const auto run = pinhole::test::run_camera_scan(dir_, plan(hardware.string(), 8)).run;
  EXPECT_NE(run.exit_code, 0);
  const std::string all = run.out + run.err;
  EXPECT_THAT(all, HasSubstr("focus"));
  EXPECT_THAT(all, HasSubstr("MOT_MOVE_ABSOLUTE to 11.5000 um"));
  EXPECT_THAT(all, HasSubstr("unplugged"));
}

TEST_F(AptCli, DevicesListsTheController) {
  pinhole::test::FtdiAptDevice device(bed_, 2, {});
  const auto run = run_command(kPinholeBin + " devices --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json d = pinhole::test::find_device(json::parse(run.out), "driver", "thorlabs-apt");
  ASSERT_FALSE(d.is_null()) << run.out;
  EXPECT_EQ(d["serial"], "83000001");
  EXPECT_EQ(d["kind"], "stage");
  EXPECT_THAT(d["profile"].get<std::string>(), HasSubstr("serial: \"83000001\""));
}
