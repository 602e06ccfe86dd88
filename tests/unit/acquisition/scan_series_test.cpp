// A list of scans end to end on the simulator: each entry its own stack and
// report, in order, a summary at the end; a bad entry refuses the whole list
// before anything moves.
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/plan/plan_series.hpp"
#include "run_command.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";
const std::string kPinhole = PINHOLE_BIN;

// bead-quick's geometry at two gains below saturation; `second` is the second entry's text.
std::string two_gains(const std::string& second = "  - name: gain-500\n") {
  return "name: two-gains\n"
         "hardware: " + kConfig + "/hardware/sim.yaml\n"
         "dyes: " + kConfig + "/dyes.yaml\n"
         "stack: {start_um: 0, step_um: 0.5, slices: 38, settle: {time_ms: 2}}\n"
         "detector: {format: mono8, roi: {x: 192, y: 192, width: 128, height: 128}}\n"
         "channels:\n"
         "  - name: red\n"
         "    dye: Texas Red\n"
         "    laser_power_pct: 100\n"
         "    gain: 500\n"
         "    offset: 8\n"
         "    pixel_dwell_us: 4\n"
         "    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}\n"
         "scans:\n"
         "  - name: gain-450\n"
         "    channels: [{name: red, gain: 450}]\n" + second;
}

TEST(ScanSeries, EachEntryRunsWithItsOwnSettingsAndOutput) {
  pinhole::test::TempDir dir;
  const PlanSeries series = load_plan_series(dir.write("series.yaml", two_gains()));
  ASSERT_EQ(series.scans.size(), 2u);
  std::vector<json> reports;
  for (const ScanPlan& plan : series.scans) {
    Instrument instrument = open_instrument_for(plan, default_registry());
    ScanOptions options;
    options.out_dir = dir.path() / "out";
    ScanControl control;
    const ScanResult result = run_scan(plan, instrument, options, control);
    ASSERT_EQ(result.outcome.state, ScanState::Completed) << result.outcome.reason;
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / (plan.name + ".ome.tif")));
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / (plan.name + ".report.json")));
    reports.push_back(result.report);
  }
  // The PMT signal grows as gain^7 (sim.yaml's preset), so the auto iso of the brighter scan is higher.
  const double iso_450 = reports[0]["settings"]["iso"], iso_500 = reports[1]["settings"]["iso"];
  EXPECT_GT(iso_500, 1.5 * iso_450);
  // Below saturation the bead measures the same at either gain (this seed: -0.01 % both).
  for (const json& r : reports) {
    ASSERT_EQ(r["objects"].size(), 1u);
    ASSERT_EQ(r["error_pct"].size(), 1u);
    EXPECT_LT(std::abs(r["error_pct"][0]["volume"].get<double>()), 0.5);
  }
}

TEST(ScanSeries, CommandRunsTheListAndPrintsTheSummary) {
  pinhole::test::TempDir dir;
  const auto plan = dir.write("series.yaml", two_gains());
  const auto out = dir.path() / "out";
  const auto run = run_command(kPinhole + " scan " + plan.string() + " -q --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("== scan 1 of 2: gain-450"));
  EXPECT_THAT(run.out, HasSubstr("== scan 2 of 2: gain-500"));
  EXPECT_THAT(run.out, HasSubstr("series two-gains: 2 of 2 scans completed"));
  // One summary row per scan, with its error against truth.
  const auto summary = run.out.substr(run.out.find("series two-gains"));
  EXPECT_THAT(summary, HasSubstr("gain-450"));
  EXPECT_THAT(summary, HasSubstr("gain-500"));
  EXPECT_THAT(summary, HasSubstr("bead-1/whole"));
  for (const char* name : {"gain-450", "gain-500"}) {
    EXPECT_TRUE(std::filesystem::exists(out / (std::string(name) + ".ome.tif"))) << name;
    const json report = json::parse(pinhole::test::read_text(out / (std::string(name) + ".report.json")));
    EXPECT_EQ(report["scan"]["state"], "completed");
    EXPECT_EQ(report["scan"]["name"], name);
  }

  const auto dry = run_command(kPinhole + " scan --dry-run " + plan.string());
  ASSERT_EQ(dry.exit_code, 0) << dry.err;
  EXPECT_THAT(dry.out, HasSubstr("series two-gains"));
  EXPECT_THAT(dry.out, HasSubstr("plan gain-450"));
  EXPECT_THAT(dry.out, HasSubstr("plan gain-500"));
  EXPECT_THAT(dry.out, HasSubstr("gain 450"));
  EXPECT_THAT(dry.out, HasSubstr("series total: 2 scans"));
}

TEST(ScanSeries, ABadLaterEntryRefusesTheListBeforeTheFirstScan) {
  pinhole::test::TempDir dir;
  const auto plan = dir.write("series.yaml", two_gains("  - name: gain-bad\n    channels: [{name: red, gain: loud}]\n"));
  const auto out = dir.path() / "out";
  const auto run = run_command(kPinhole + " scan " + plan.string() + " -q --out " + out.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("series.yaml:18:34: scans[1].channels[0].gain must be a number (got 'loud')"));
  EXPECT_FALSE(std::filesystem::exists(out / "gain-450.ome.tif")) << "nothing runs when any entry is bad";
  const auto validate = run_command(kPinhole + " validate " + plan.string());
  EXPECT_EQ(validate.exit_code, 2);
  EXPECT_THAT(validate.err, HasSubstr(":18:34: scans[1].channels[0].gain"));
}

}  // namespace
