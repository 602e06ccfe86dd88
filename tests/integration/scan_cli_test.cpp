// The pinhole binary end to end on the simulator: the demo scan, its stack as
// tifffile and ImageJ see it, and `pinhole measure` of the same data written by
// pinhole and by tifffile giving the live numbers.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "measure_options.hpp"
#include "run_command.hpp"
#include "scanned_plan.hpp"
#include "sim_fault_profile.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;
const std::string kPython = "/usr/bin/python3";

bool have_tifffile() {
  return run_command(kPython + " -c 'import tifffile, numpy'").exit_code == 0;
}

class DemoScan : public pinhole::test::ScannedPlanTest<DemoScan> {
 public:
  static constexpr const char* kPlan = "bead-dual-pass";
  static constexpr const char* kMeasureKeys = "";
};

TEST_F(DemoScan, MeasuresTheBeadWithin2PercentOfTruth) {
  const json& r = report();
  EXPECT_EQ(r["scan"]["state"], "completed");
  EXPECT_EQ(r["scan"]["frames_acquired"], 140);
  ASSERT_EQ(r["objects"].size(), 1u) << r["objects"].dump(2);
  ASSERT_EQ(r["error_pct"].size(), 1u);
  const double v = r["error_pct"][0]["volume"], a = r["error_pct"][0]["area"];
  EXPECT_LT(std::abs(v), 2.0);
  EXPECT_LT(std::abs(a), 2.0);
  EXPECT_FALSE(r["objects"][0]["touches_border"]);
  // The table on stdout shows measured, truth and error side by side.
  EXPECT_THAT(scanned_->command.out, HasSubstr("truth_V_um3"));
  EXPECT_THAT(scanned_->command.out, HasSubstr("%"));
}

TEST_F(DemoScan, NoSinkDroppedOrWaitedOnAFrame) {
  const json& counters = report()["scan"]["counters"];
  ASSERT_TRUE(counters.is_array() && !counters.empty()) << report()["scan"].dump(2);
  for (const auto& c : counters) {
    EXPECT_EQ(c["dropped"], 0) << c.dump();
    EXPECT_EQ(c["received"], 140) << c.dump();
    EXPECT_EQ(c["processed"], 140) << c.dump();
    EXPECT_EQ(c["error"], "") << c.dump();
  }
}

// Wall-clock timings (the 50 ms figure itself is a benchmark matter, tests/bench).
TEST_F(DemoScan, ReportCarriesWallClockTimings) {
  const json& t = report()["scan"]["timings"];
  ASSERT_TRUE(t.is_object()) << report()["scan"].dump(2);
  const double wall_s = t["wall_s"];
  EXPECT_GT(wall_s, 0.0);
  ASSERT_TRUE(t["final_after_last_frame_ms"].is_number()) << t.dump();
  const double lag = t["final_after_last_frame_ms"];
  EXPECT_GE(lag, 0.0);
  EXPECT_LT(lag, wall_s * 1e3);
  ASSERT_EQ(t["final_after_channel_last_frame_ms"].size(), 1u) << t.dump();
  // One channel: its last frame is the scan's last frame.
  EXPECT_DOUBLE_EQ(t["final_after_channel_last_frame_ms"]["red"].get<double>(), lag);
  EXPECT_EQ(report()["scan"]["stack_bigtiff"], false);
}

TEST_F(DemoScan, CoarseResultFromPassOneExists) {
  const json& coarse = report()["scan"]["coarse"]["red"];
  ASSERT_EQ(coarse["objects"].size(), 1u);
  const double coarse_v = coarse["objects"][0]["volume_um3"];
  const double final_v = report()["objects"][0]["volume_um3"];
  EXPECT_NEAR(coarse_v, final_v, 0.03 * final_v);
}

TEST_F(DemoScan, TifffileSeesShapeCalibrationChannelsAndZOrder) {
  if (!have_tifffile()) GTEST_SKIP() << "/usr/bin/python3 has no tifffile (tools/install-deps.sh installs it)";
  const auto seen = run_command(kPython + " " + kSource + "/tests/integration/inspect_with_tifffile.py " + stack());
  ASSERT_EQ(seen.exit_code, 0) << seen.err;
  const json t = json::parse(seen.out);
  EXPECT_TRUE(t["is_ome"]);
  EXPECT_EQ(t["shape"], json::parse("[140, 512, 512]"));
  EXPECT_EQ(t["dtype"], "uint8");
  EXPECT_EQ(t["SizeZ"], "140");
  EXPECT_EQ(t["SizeC"], "1");
  EXPECT_NEAR(std::stod(t["PhysicalSizeX"].get<std::string>()), 0.1946, 1e-12);
  EXPECT_NEAR(std::stod(t["PhysicalSizeZ"].get<std::string>()), 0.1311, 1e-12);
  EXPECT_EQ(t["channels"][0]["Name"], "red");
  EXPECT_EQ(t["channels"][0]["Fluor"], "Texas Red");
  EXPECT_EQ(t["position_z_unit"], json::parse("[\"µm\"]"));
  const auto& z = t["position_z"];
  ASSERT_EQ(z.size(), 140u);
  for (std::size_t i = 1; i < z.size(); ++i) EXPECT_GT(z[i].get<double>(), z[i - 1].get<double>()) << i;
  // Planes in z order: the bead's brightness rises then falls once, no comb from pass interleaving.
  const auto& means = t["plane_means"];
  int direction_changes = 0;
  for (std::size_t i = 2; i < means.size(); ++i) {
    const double d1 = means[i - 1].get<double>() - means[i - 2].get<double>();
    const double d2 = means[i].get<double>() - means[i - 1].get<double>();
    if (d1 * d2 < 0 && std::abs(d1) > 0.5 && std::abs(d2) > 0.5) ++direction_changes;
  }
  EXPECT_LE(direction_changes, 1);
}

TEST_F(DemoScan, ImageJGetsThePixelSize) {
  const std::string jar = "/usr/share/java/ij.jar";
  if (!std::filesystem::exists(jar) || run_command("command -v javac").exit_code != 0) {
    GTEST_SKIP() << "ImageJ or javac missing (tools/install-deps.sh installs them)";
  }
  pinhole::test::TempDir classes;
  const auto compile = run_command("javac -cp " + jar + " -d " + classes.path().string() + " " +
                                   std::string(PINHOLE_READERS_DIR) + "/IJInfo.java");
  ASSERT_EQ(compile.exit_code, 0) << compile.err;
  const auto info = run_command("java -Djava.awt.headless=true -cp " + jar + ":" + classes.path().string() +
                                " IJInfo " + stack());
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("w=512 h=512"));
  EXPECT_THAT(info.out, HasSubstr("pw=0.1946"));
}

// `pinhole measure` with the settings the live measurement used, taken from its report.
json measure_json(const std::string& stack_path, const json& live, const std::string& extra = "") {
  const json& s = live["settings"];
  const std::string options = " --min-object-um3 " + s["min_object_um3"].dump() + " --auto-iso-stride " +
                              s["auto_iso_stride"].dump() + pinhole::test::prefilter_and_blur_options(s);
  const auto r = run_command(kPinhole + " measure --json" + options + extra + " " + stack_path);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json();
}

void expect_same_objects(const json& live, const json& measured) {
  ASSERT_EQ(live["objects"].size(), measured["objects"].size());
  for (std::size_t i = 0; i < live["objects"].size(); ++i) {
    for (const char* key : {"volume_um3", "enclosed_volume_um3", "area_um2", "centroid_um", "voxels", "iso"}) {
      EXPECT_EQ(live["objects"][i][key], measured["objects"][i][key]) << key;  // to the bit
    }
  }
  EXPECT_EQ(live["settings"]["iso"], measured["settings"]["iso"]);
}

TEST_F(DemoScan, MeasuringTheWrittenStackGivesTheLiveNumbers) {
  expect_same_objects(report(), measure_json(stack(), report()));
}

TEST_F(DemoScan, MeasuringWithSeveralThreadsGivesTheLiveNumbers) {
  expect_same_objects(report(), measure_json(stack(), report(), " --threads 3"));
}

TEST_F(DemoScan, MeasuringTheStackRewrittenByTifffileGivesTheLiveNumbers) {
  if (!have_tifffile()) GTEST_SKIP() << "/usr/bin/python3 has no tifffile";
  pinhole::test::TempDir dir;
  const std::string copy = (dir.path() / "by-tifffile.ome.tif").string();
  const auto rewrite = run_command(kPython + " " + kSource + "/tests/integration/rewrite_with_tifffile.py " +
                                   stack() + " " + copy);
  ASSERT_EQ(rewrite.exit_code, 0) << rewrite.err;
  expect_same_objects(report(), measure_json(copy, report()));
}

TEST(PinholeCli, VersionAndHelp) {
  const auto v = run_command(kPinhole + " --version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_THAT(v.out, HasSubstr("pinhole 0."));
  for (const char* cmd : {"", "scan ", "measure ", "validate "}) {
    const auto h = run_command(kPinhole + " " + cmd + "--help");
    EXPECT_EQ(h.exit_code, 0) << cmd;
    EXPECT_THAT(h.out, HasSubstr("Usage")) << cmd;
  }
}

TEST(PinholeCli, BadInputGivesOneMessageAndExitCode2) {
  pinhole::test::TempDir dir;
  const auto plan = dir.write("bad.yaml", "name: x\nhardware: " + kSource +
                                              "/config/hardware/sim.yaml\nstack:\n  start_um: 0\n"
                                              "  step_um: -0.2\n  slices: 3\nchannels: []\n");
  for (const char* cmd : {"validate", "scan"}) {
    const auto r = run_command(kPinhole + " " + cmd + " " + plan.string());
    EXPECT_EQ(r.exit_code, 2) << cmd;
    // One line: the place, what was expected, and how to cover z below the start.
    EXPECT_THAT(r.err, ::testing::StartsWith(plan.string() + ":5:12: stack.step_um must be > 0 (got -0.2): ")) << cmd;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  const auto garbage = dir.write("garbage.tif", "this is not a TIFF file at all");
  const auto m = run_command(kPinhole + " measure " + garbage.string());
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_THAT(m.err, HasSubstr(garbage.string()));
  EXPECT_EQ(run_command(kPinhole + " measure").exit_code, 2);         // missing argument
  EXPECT_EQ(run_command(kPinhole + " frobnicate").exit_code, 2);      // unknown command
  EXPECT_EQ(run_command(kPinhole + " validate /nonexistent.yaml").exit_code, 2);
}

TEST(PinholeCli, ValidateAcceptsTheShippedConfigs) {
  for (const char* file : {"config/scans/bead-dual-pass.yaml", "config/hardware/sim.yaml", "config/dyes.yaml"}) {
    const auto r = run_command(kPinhole + " validate " + kSource + "/" + file);
    EXPECT_EQ(r.exit_code, 0) << file << r.err;
    EXPECT_THAT(r.out, HasSubstr("valid"));
  }
}

}  // namespace

namespace {

TEST(PinholeCli, SimulateWritesStackReportAndTruthOfTheGivenSpecimen) {
  pinhole::test::TempDir dir;
  const auto out = dir.path() / "chondron.ome.tif";
  const auto r = run_command(kPinhole + " simulate " + kSource + "/config/specimens/chondron.yaml --plan " +
                             kSource + "/config/scans/bead-quick.yaml --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out));
  const json truth = json::parse(pinhole::test::read_text(dir.path() / "chondron.truth.json"));
  std::set<std::string> compartments;
  for (const auto& t : truth) compartments.insert(t["compartment"].get<std::string>());
  EXPECT_EQ(compartments, (std::set<std::string>{"cell", "capsule", "chondron"}));
  const json report = json::parse(pinhole::test::read_text(dir.path() / "chondron.report.json"));
  EXPECT_EQ(report["truth"], truth);
  const auto bad = run_command(kPinhole + " simulate /nonexistent.yaml --plan " + kSource +
                               "/config/scans/bead-quick.yaml --out " + out.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("no such specimen file"));
}

}  // namespace

namespace {

// A single upward pass finishes without reordering; its first page must still
// match the others (it once came out with libtiff's chopped strips).
TEST(PinholeCli, SinglePassStackOpensInTifffile) {
  if (!have_tifffile()) GTEST_SKIP() << "/usr/bin/python3 has no tifffile";
  pinhole::test::TempDir dir;
  const auto r = run_command(kPinhole + " scan -q " + kSource + "/config/scans/bead-quick.yaml --out " +
                             dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto seen = run_command(kPython + " " + kSource + "/tests/integration/inspect_with_tifffile.py " +
                                (dir.path() / "bead-quick.ome.tif").string());
  ASSERT_EQ(seen.exit_code, 0) << seen.err;
  EXPECT_EQ(json::parse(seen.out)["shape"], json::parse("[38, 128, 128]"));
}

}  // namespace

namespace {

TEST(PinholeCli, DryRunSaysWhetherTheStackIsClassicTiffOrBigTiff) {
  const auto demo = run_command(kPinhole + " scan --dry-run " + kSource + "/config/scans/bead-dual-pass.yaml");
  ASSERT_EQ(demo.exit_code, 0) << demo.err;
  EXPECT_THAT(demo.out, HasSubstr("stack: bead-dual-pass.ome.tif, 140 plane(s) of 512x512 Mono8, file about 37.0 MB: "
                                  "classic TIFF"));
  // 2 channels x 300 slices of 2048 x 2048 x 16 bit: 5 GiB, so BigTIFF. Only planned, never written,
  // on a simulated confocal whose field holds that ROI.
  pinhole::test::TempDir dir;
  std::string profile = pinhole::test::sim_profile_with_faults("[]");
  profile.replace(profile.find("field_px: [512, 512]"), 20, "field_px: [2048, 2048]");
  const auto wide = dir.write("wide-field.yaml", profile);
  const auto big = dir.write("big.yaml", "name: big\nhardware: " + wide.string() + "\ndyes: " +
                                             kSource + "/config/dyes.yaml\n"
                                             "stack: {start_um: 0, step_um: 0.1, slices: 300}\n"
                                             "detector: {format: mono16, roi: {width: 2048, height: 2048}}\n"
                                             "channels:\n"
                                             "  - {name: green, dye: CMFDA, laser_power_pct: 10, gain: 600, pixel_dwell_us: 1}\n"
                                             "  - {name: red, dye: Texas Red, laser_power_pct: 10, gain: 600, pixel_dwell_us: 1}\n");
  const auto r = run_command(kPinhole + " scan --dry-run " + big.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("stack: big.ome.tif, 600 plane(s) of 2048x2048 Mono16, file about 5034.4 MB: BigTIFF "
                               "(more than classic TIFF's 4 GiB)"));
}

}  // namespace
