// `pinhole measure` of each stack `pinhole scan` wrote, given nothing but the
// stack: every example plan the simulator runs (single scans, a list of
// scans, one and two channels, one and two passes), every measured channel,
// the scan report's numbers to the bit, every setting taken from the stack.
// Then the figures the docs quote from the same scans (documented_figures.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "documented_figures.hpp"
#include "pinhole/acquisition/engine/stack_writer_sink.hpp"
#include "pinhole/acquisition/plan/plan_series.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "run_command.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;

std::vector<std::string> example_plans() {
  std::vector<std::string> plans;
  for (const auto& entry : std::filesystem::directory_iterator(kSource + "/config/scans"))
    if (entry.path().extension() == ".yaml") plans.push_back(entry.path().stem().string());
  std::sort(plans.begin(), plans.end());
  return plans;
}

// Every device of the plan's hardware profile is the simulator's.
bool simulator_runs(const pinhole::acquisition::ScanPlan& plan) {
  const auto profile = pinhole::drivers::ConfigNode::load_file(plan.hardware_profile);
  for (const char* device : {"stage", "detector", "light_path"})
    if (profile.child(device).string("driver") != "sim") return false;
  return true;
}

json objects_of(const json& report, const std::string& channel) {
  json out = json::array();
  for (const auto& o : report["objects"])
    if (o["channel"] == channel) out.push_back(o);
  return out;
}

// The level the report gives the channel: one number when it measured one channel.
json iso_of(const json& report, const std::string& channel) {
  const json& iso = report["settings"]["iso"];
  return iso.is_object() ? iso[channel] : iso;
}

// A time-lapse example shortened to its first two points, its paths made
// absolute (the copy lives elsewhere); other plans as they are.
std::string as_run(const std::string& plan_file, const pinhole::test::TempDir& dir) {
  std::string text = pinhole::test::read_text(plan_file);
  if (text.find("\ntime:") == std::string::npos) return plan_file;
  text =
      std::regex_replace(text, std::regex("\ntime: [^\n]*"), "\ntime: {interval_s: 30, points: 2}");
  text = std::regex_replace(text, std::regex(": \\.\\./"), ": " + kSource + "/config/");
  text += "dyes: " + kSource + "/config/dyes.yaml\n";
  return dir.write("first-points.yaml", text).string();
}

// Where a scan of `plan` left a stack and its report: a time-lapse's first point.
std::filesystem::path scan_file(const std::filesystem::path& out,
                                const pinhole::acquisition::ScanPlan& plan,
                                const std::string& suffix) {
  if (!plan.time) return out / (plan.name + suffix);
  return out / (plan.name + ".points") / (plan.name + "-t001" + suffix);
}

class ExamplePlan : public testing::TestWithParam<std::string> {};

TEST_P(ExamplePlan, RemeasuringGivesTheScansNumbersToTheBitAndTheDocsQuoteThem) {
  const std::string plan_file = kSource + "/config/scans/" + GetParam() + ".yaml";
  const auto series = pinhole::acquisition::load_plan_series(plan_file);
  if (!std::all_of(series.scans.begin(), series.scans.end(), simulator_runs))
    GTEST_SKIP() << GetParam() << " needs hardware the simulator does not stand in for";
  pinhole::test::TempDir dir;
  pinhole::test::TempDir copies;
  // A time-lapse keeps its point stacks, which are measured again here.
  const std::string keep = series.scans.front().time ? " --keep-point-stacks" : "";
  const auto scan = run_command(kPinhole + " scan -q" + keep + " " + as_run(plan_file, copies) +
                                " --out " + dir.path().string());
  ASSERT_EQ(scan.exit_code, 0) << scan.out << scan.err;

  int channels_compared = 0;
  for (const auto& plan : series.scans) {
    const json report =
        json::parse(pinhole::test::read_text(scan_file(dir.path(), plan, ".report.json")));
    const std::string stack = scan_file(dir.path(), plan, ".ome.tif").string();
    bool first = true;
    for (const auto& channel : plan.channels) {
      if (!channel.measure) continue;
      SCOPED_TRACE(plan.name + " channel " + channel.name);
      const auto r =
          run_command(kPinhole + " measure --json --channel \"" + channel.name + "\" " + stack);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const json measured = json::parse(r.out);
      const json live = objects_of(report, channel.name);
      ASSERT_FALSE(live.empty());
      // Every number of every object: volume, area, centroid, voxels, corrections, its level.
      EXPECT_EQ(objects_of(measured, channel.name), live);
      EXPECT_EQ(measured["small_objects"][channel.name], report["small_objects"][channel.name]);
      EXPECT_EQ(iso_of(measured, channel.name), iso_of(report, channel.name));

      const json& s = measured["settings"];
      for (const auto& [key, source] : s["settings_source"].items())
        EXPECT_EQ(source, key == "threads" ? "default" : "stack") << key;
      EXPECT_EQ(s["psf"]["source"], "stack");
      EXPECT_EQ(s["psf"]["recorded_source"], pinhole::acquisition::blur_sigma_source(channel));
      if (first) {  // the scan report's settings are its first measured channel's
        for (const char* key :
             {"iso_mode", "vertices", "ambiguity", "prefilter", "gaussian_sigma_um",
              "blur_sigma_um", "axial_scale", "min_object_um3", "auto_iso_stride"})
          EXPECT_EQ(s[key], report["settings"][key]) << key;
        first = false;
      }
      ++channels_compared;
    }
  }
  EXPECT_GT(channels_compared, 0);
  const int quoted = pinhole::test::expect_documented_figures(GetParam(), kSource, dir.path());
  EXPECT_EQ(quoted == 0, pinhole::test::documented_figures(GetParam()).empty());
}

INSTANTIATE_TEST_SUITE_P(Remeasure, ExamplePlan, testing::ValuesIn(example_plans()),
                         [](const testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
