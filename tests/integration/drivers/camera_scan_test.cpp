// `pinhole scan` end to end on mixed rigs: a real-driver (Aravis) detector with
// the simulated stage and light path, written to OME-TIFF and measured.
// The in-process Fake camera needs nothing; the GigE Vision fake camera runs in
// this process's own network namespace (each ctest case is its own process).
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fake_gv_camera.hpp"
#include "run_command.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;
const std::string kChecker = std::string(DRIVERS_IT_DIR) + "/check_camera_stack.py";

// Frames stay under 8 KiB (one TIFF strip): larger ones currently hit a storage
// bug (first IFD with RowsPerStrip 42, the rest 64; tifffile: "incompatible keyframe").
std::string plan(const std::string& hardware, const std::string& format, int slices) {
  return "name: camera-scan\n"
         "hardware: " + hardware + "\n"
         "dyes: " + kSource + "/config/dyes.yaml\n"
         "stack: {start_um: 1.0, step_um: 0.5, slices: " + std::to_string(slices) + ", settle: {time_ms: 2}}\n"
         "detector: {format: " + format + ", roi: {width: 64, height: 48}, frame_timeout_ms: 3000}\n"
         "channels:\n"
         "  - name: green\n"
         "    dye: CMFDA\n"
         "    laser_power_pct: 10\n"
         "    gain: 0\n"
         "    exposure_us: 10000\n"
         "    measure: {iso: 100}\n";
}

struct ScanResult {
  pinhole::test::CommandResult run;
  json report;
  json stack;
};

ScanResult scan(const pinhole::test::TempDir& dir, const std::string& plan_text) {
  ScanResult r;
  const auto plan_file = dir.write("camera-scan.yaml", plan_text);
  r.run = run_command(kPinhole + " scan " + plan_file.string() + " -q --out " + (dir.path() / "out").string());
  const auto report = dir.path() / "out" / "camera-scan.report.json";
  if (std::filesystem::exists(report)) r.report = json::parse(pinhole::test::read_text(report));
  const auto check = run_command("/usr/bin/python3 " + kChecker + " " + (dir.path() / "out" / "camera-scan.ome.tif").string());
  if (check.exit_code == 0) r.stack = json::parse(check.out);
  else std::fprintf(stderr, "checker: %s\n", check.err.c_str());
  return r;
}

void expect_complete_camera_stack(const ScanResult& r, int slices, const std::string& dtype) {
  ASSERT_EQ(r.run.exit_code, 0) << r.run.out << r.run.err;
  ASSERT_TRUE(r.report.is_object());
  EXPECT_EQ(r.report["scan"]["state"], "completed");
  EXPECT_EQ(r.report["scan"]["frames_acquired"], slices);
  // Measured: the measurer saw the camera's ramps above iso 100.
  EXPECT_FALSE(r.report["objects"].empty()) << r.report.dump(2);
  ASSERT_TRUE(r.stack.is_object()) << "tifffile could not read the stack";
  EXPECT_TRUE(r.stack["is_ome"]);
  EXPECT_EQ(r.stack["shape"].back(), 64);
  EXPECT_EQ(r.stack["shape"][r.stack["shape"].size() - 2], 48);
  EXPECT_EQ(r.stack["dtype"], dtype);
  ASSERT_EQ(r.stack["pattern_base"].size(), static_cast<std::size_t>(slices));
  for (std::size_t i = 0; i < r.stack["pattern_base"].size(); ++i) {
    EXPECT_FALSE(r.stack["pattern_base"][i].is_null()) << "plane " << i << " is not an intact camera frame";
  }
  // z comes from the simulated stage's read-back: within its noise of the plan.
  ASSERT_EQ(r.stack["position_z"].size(), static_cast<std::size_t>(slices));
  for (int i = 0; i < slices; ++i) {
    EXPECT_NEAR(r.stack["position_z"][i].get<double>(), 1.0 + 0.5 * i, 0.02) << "plane " << i;
  }
}

}  // namespace

TEST(CameraScan, FakeAravisCameraWithSimulatedStageAndLightPath) {
  pinhole::test::TempDir dir;
  const ScanResult r = scan(dir, plan(kSource + "/config/hardware/aravis-sim-stage.yaml", "mono8", 10));
  expect_complete_camera_stack(r, 10, "uint8");
}

TEST(CameraScan, GigEVisionCameraSoftwareTriggeredPerSlice) {
  if (!pinhole::test::in_private_netns()) {
    std::printf("[ NOTE     ] no private network namespace (%s): GigE Vision scan skipped; "
                "CameraScan.FakeAravisCameraWithSimulatedStageAndLightPath covers the in-process Fake\n",
                pinhole::test::netns_problem().c_str());
    GTEST_SKIP() << pinhole::test::netns_problem();
  }
  pinhole::test::FakeGvCamera camera("GVSCAN01");
  pinhole::test::TempDir dir;
  // The example profile with the camera swapped for the GigE Vision one.
  std::string profile = pinhole::test::read_text(kSource + "/config/hardware/aravis-sim-stage.yaml");
  const std::string fake = "  fake_interface: true\n  device: {id: Fake_1}\n";
  ASSERT_NE(profile.find(fake), std::string::npos);
  profile.replace(profile.find(fake), fake.size(), "  device: {address: 127.0.0.1}\n");
  const std::string dirs = "../";
  for (std::size_t at; (at = profile.find(dirs)) != std::string::npos;) profile.replace(at, dirs.size(), kSource + "/config/");
  const auto hardware = dir.write("gv-sim-stage.yaml", profile);
  const ScanResult r = scan(dir, plan(hardware.string(), "mono16", 8));
  expect_complete_camera_stack(r, 8, "uint16");
  // One software trigger per slice: consecutive frames, none skipped or repeated.
  const json& bases = r.stack["pattern_base"];
  for (std::size_t i = 1; i < bases.size(); ++i) {
    if (bases[i].is_null() || bases[i - 1].is_null()) continue;
    EXPECT_EQ((bases[i].get<int>() - bases[i - 1].get<int>() + 255) % 255, 1) << "plane " << i;
  }
}

TEST(CameraScan, DevicesListsTheGigEVisionCamera) {
  if (!pinhole::test::in_private_netns()) GTEST_SKIP() << pinhole::test::netns_problem();
  pinhole::test::FakeGvCamera camera("GVLIST01");
  const auto run = run_command(kPinhole + " devices --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json list = json::parse(run.out);
  bool found = false;
  for (const auto& d : list) {
    if (d["serial"] == "GVLIST01") {
      found = true;
      EXPECT_EQ(d["driver"], "aravis");
      EXPECT_EQ(d["kind"], "detector");
      EXPECT_THAT(d["profile"].get<std::string>(), HasSubstr("device: {serial: \"GVLIST01\"}"));
    }
  }
  EXPECT_TRUE(found) << run.out;
  const auto table = run_command(kPinhole + " devices");
  EXPECT_THAT(table.out, HasSubstr("aravis"));
  EXPECT_THAT(table.out, HasSubstr("GVLIST01"));
}

TEST(CameraScan, ABadCameraSettingFailsTheScanWithTheFeatureNamed) {
  pinhole::test::TempDir dir;
  std::string text = plan(kSource + "/config/hardware/aravis-sim-stage.yaml", "mono8", 3);
  text.replace(text.find("gain: 0"), 7, "gain: 50");  // GainRaw goes to 10 on the fake
  const auto plan_file = dir.write("camera-scan.yaml", text);
  const auto run = run_command(kPinhole + " scan " + plan_file.string() + " -q --out " + (dir.path() / "out").string());
  EXPECT_NE(run.exit_code, 0);
  EXPECT_THAT(run.out + run.err, HasSubstr("GainRaw = 50"));
}
