// `pinhole scan` end to end on mixed rigs: a real-driver (Aravis) detector with
// the simulated stage and light path, written to OME-TIFF and measured.
// The in-process Fake camera needs nothing; the GigE Vision fake camera runs in
// this process's own network namespace (each ctest case is its own process).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "camera_scan_cli.hpp"
#include "fake_gv_camera.hpp"
#include "ome_instrument_check.hpp"

using nlohmann::json;
using pinhole::test::CameraPlan;
using pinhole::test::kPinholeBin;
using pinhole::test::kSourceDir;
using pinhole::test::run_command;
using ScanResult = pinhole::test::CameraScanOutput;
using ::testing::HasSubstr;

namespace {

CameraPlan plan(const std::string& hardware, const std::string& format, int slices) {
  CameraPlan p;
  p.hardware = hardware;
  p.format = format;
  p.slices = slices;
  return p;
}

ScanResult scan(const pinhole::test::TempDir& dir, const CameraPlan& p) { return pinhole::test::run_camera_scan(dir, p); }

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
  const ScanResult r = scan(dir, plan(kSourceDir + "/config/hardware/aravis-sim-stage.yaml", "mono8", 10));
  expect_complete_camera_stack(r, 10, "uint8");
  // The images are the camera's, not the simulated specimen's: nothing to compare with.
  EXPECT_FALSE(r.report.contains("truth")) << r.report.dump(2);
  EXPECT_FALSE(r.report.contains("error_pct"));
  // Which camera took them, and what its stream did.
  const json& camera = r.report["devices"]["detector"];
  EXPECT_EQ(camera["driver"], "aravis");
  EXPECT_EQ(camera["name"], "camera");
  EXPECT_EQ(camera["vendor"], "Aravis");
  EXPECT_FALSE(camera["model"].get<std::string>().empty());
  EXPECT_FALSE(camera["serial"].get<std::string>().empty());
  EXPECT_FALSE(camera["firmware"].get<std::string>().empty());
  EXPECT_EQ(camera["connection"], "Aravis Fake_1");
  EXPECT_EQ(camera["frames"]["delivered"], 10);
  EXPECT_EQ(camera["frames"]["wrong_geometry"], 0);
  EXPECT_GE(camera["stream"]["n_completed_buffers"].get<int>(), 10);
  EXPECT_EQ(camera["stream"]["n_failures"], 0);
  EXPECT_EQ(r.report["devices"]["stage"]["driver"], "sim");
  EXPECT_EQ(r.report["devices"]["light_path"]["driver"], "sim");
  // The stack names the same camera in its OME Instrument, links the channel to
  // it with the plan's gain and offset, and names the stage; tifffile and
  // pinhole's reader read it, and a copy tifffile writes.
  const json seen = pinhole::test::expect_instrument_round_trip(kPinholeBin, dir.path() / "out/camera-scan.ome.tif",
                                                                r.report, dir.path());
  ASSERT_FALSE(seen.is_null());
  const json& detector = seen["detectors"][0];
  EXPECT_EQ(detector["Manufacturer"], camera["vendor"]);
  EXPECT_EQ(detector["Model"], camera["model"]);
  // xml2dict turns attribute values that look like numbers into numbers.
  const auto text = [](const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
  EXPECT_EQ(text(detector["SerialNumber"]), camera["serial"].get<std::string>());
  EXPECT_EQ(detector["annotation"]["driver"], "aravis");
  EXPECT_EQ(detector["annotation"]["name"], "camera");
  EXPECT_EQ(detector["annotation"]["firmware"], camera["firmware"]);
  EXPECT_EQ(detector["annotation"]["connection"], "Aravis Fake_1");
  const json& settings = seen["images"][0]["channels"][0]["detector_settings"];
  EXPECT_EQ(settings["Gain"], 0);
  EXPECT_EQ(settings["Offset"], 0);
  EXPECT_EQ(seen["stage"]["stage.driver"], "sim");
  EXPECT_EQ(seen["stage"]["stage.name"], "focus");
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
  std::string profile = pinhole::test::read_text(kSourceDir + "/config/hardware/aravis-sim-stage.yaml");
  const std::string fake = "  fake_interface: true\n  device: {id: Fake_1}\n";
  ASSERT_NE(profile.find(fake), std::string::npos);
  profile.replace(profile.find(fake), fake.size(), "  device: {address: 127.0.0.1}\n");
  const std::string dirs = "../";
  for (std::size_t at; (at = profile.find(dirs)) != std::string::npos;) profile.replace(at, dirs.size(), kSourceDir + "/config/");
  const auto hardware = dir.write("gv-sim-stage.yaml", profile);
  const ScanResult r = scan(dir, plan(hardware.string(), "mono16", 8));
  expect_complete_camera_stack(r, 8, "uint16");
  const json& detector = r.report["devices"]["detector"];
  EXPECT_EQ(detector["serial"], "GVSCAN01");
  EXPECT_EQ(detector["connection"], "GigE Vision 127.0.0.1");
  EXPECT_EQ(detector["frames"]["delivered"], 8);
  EXPECT_GT(detector["stream"]["n_received_packets"].get<int>(), 0);
  EXPECT_EQ(detector["stream"]["n_missing_packets"], 0);
  EXPECT_TRUE(detector["stream"].contains("n_resent_packets"));
  EXPECT_FALSE(r.report.contains("truth"));
  const json seen = pinhole::test::expect_instrument_round_trip(kPinholeBin, dir.path() / "out/camera-scan.ome.tif",
                                                                r.report, dir.path());
  ASSERT_FALSE(seen.is_null());
  EXPECT_EQ(seen["detectors"][0]["SerialNumber"], "GVSCAN01");
  EXPECT_EQ(seen["detectors"][0]["Manufacturer"], "Aravis");
  EXPECT_EQ(seen["detectors"][0]["annotation"]["connection"], "GigE Vision 127.0.0.1");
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
  const auto run = run_command(kPinholeBin + " devices --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json d = pinhole::test::find_device(json::parse(run.out), "serial", "GVLIST01");
  ASSERT_FALSE(d.is_null()) << run.out;
  EXPECT_EQ(d["driver"], "aravis");
  EXPECT_EQ(d["kind"], "detector");
  EXPECT_THAT(d["profile"].get<std::string>(), HasSubstr("device: {serial: \"GVLIST01\"}"));
  const auto table = run_command(kPinholeBin + " devices");
  EXPECT_THAT(table.out, HasSubstr("aravis"));
  EXPECT_THAT(table.out, HasSubstr("GVLIST01"));
}

TEST(CameraScan, ABadCameraSettingFailsTheScanWithTheFeatureNamed) {
  pinhole::test::TempDir dir;
  CameraPlan p = plan(kSourceDir + "/config/hardware/aravis-sim-stage.yaml", "mono8", 3);
  p.gain = 50;  // GainRaw goes to 10 on the fake
  const ScanResult r = scan(dir, p);
  EXPECT_NE(r.run.exit_code, 0);
  EXPECT_THAT(r.run.out + r.run.err, HasSubstr("GainRaw = 50"));
}
