#include "pinhole/acquisition/daemon/plan_intake.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/drivers/config_node.hpp"
#include "run_command.hpp"

namespace pinhole::acquisition::daemon {
namespace {

using ::testing::HasSubstr;
const std::string kSource = PINHOLE_SOURCE_DIR;

PlanIntakePolicy policy() { return PlanIntakePolicy::beside_profile(kSource + "/config/hardware/sim.yaml"); }

std::string example_plan() { return test::read_text(kSource + "/config/scans/bead-single-pass.yaml"); }

std::string refusal(const std::string& text) {
  try {
    parse_submitted_plan(text, "request body", policy());
  } catch (const drivers::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(PlanIntake, TheExamplePlanSubmitsUnchanged) {
  const ScanPlan plan = parse_submitted_plan(example_plan(), "request body", policy());
  EXPECT_EQ(plan.name, "bead-single-pass");
  EXPECT_EQ(plan.grid.slices, 70);
  EXPECT_EQ(plan.hardware_profile, kSource + "/config/hardware/sim.yaml");
}

TEST(PlanIntake, JsonBodiesWork) {
  const std::string json = R"({"name": "j", "hardware": "../hardware/sim.yaml",
    "stack": {"start_um": 0, "step_um": 0.5, "slices": 4},
    "channels": [{"name": "red", "dye": "Texas Red", "laser_power_pct": 50, "gain": 500, "exposure_us": 100}]})";
  EXPECT_EQ(parse_submitted_plan(json, "request body", policy()).grid.slices, 4);
}

TEST(PlanIntake, APlanForOtherHardwareIsRefusedAtItsKey) {
  std::string text = example_plan();
  text.replace(text.find("../hardware/sim.yaml"), 20, "../hardware/other.yaml");
  const std::string message = refusal(text);
  EXPECT_THAT(message, HasSubstr("request body:4:11: hardware names"));
  EXPECT_THAT(message, HasSubstr("this daemon drives"));
}

TEST(PlanIntake, TheSameProfileByAbsolutePathIsAccepted) {
  std::string text = example_plan();
  text.replace(text.find("../hardware/sim.yaml"), 20, kSource + "/config/hardware/../hardware/sim.yaml");
  EXPECT_EQ(refusal(text), "");
}

TEST(PlanIntake, DyeLibrariesOutsideTheConfigTreeAreRefused) {
  const std::string text = example_plan() + "dyes: /etc/passwd\n";
  EXPECT_THAT(refusal(text), HasSubstr("dyes must name a dye library inside"));
  EXPECT_THAT(refusal(example_plan() + "dyes: ../../../etc/passwd\n"), HasSubstr("dyes must name"));
}

TEST(PlanIntake, ErrorsNameTheRequestBodyLineAndColumn) {
  EXPECT_THAT(refusal("name: [\n"), HasSubstr("request body:2:1: invalid YAML"));
  EXPECT_THAT(refusal("{\"name\": \"x\",,}"), HasSubstr("request body:1:"));
  EXPECT_THAT(refusal(""), HasSubstr("top level must be a mapping"));
  std::string typo = example_plan();
  typo.replace(typo.find("slices: 70"), 10, "slices: lots");
  EXPECT_THAT(refusal(typo), HasSubstr("request body:8:11: stack.slices"));
  EXPECT_THAT(refusal(example_plan() + "colour: red\n"), HasSubstr("colour is not a known key"));
}

std::string series_refusal(const std::string& text) {
  try {
    parse_submitted_series(text, "request body", policy());
  } catch (const drivers::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(PlanIntake, TheGainSeriesSubmitsAsOneSeriesOfFourScans) {
  const std::string text = test::read_text(kSource + "/config/scans/bead-gain-series.yaml");
  const PlanSeries series = parse_submitted_series(text, "request body", policy());
  EXPECT_TRUE(series.is_list);
  EXPECT_EQ(series.name, "bead-gain-series");
  ASSERT_EQ(series.scans.size(), 4u);
  EXPECT_EQ(series.scans[0].name, "bead-gain-400");
  EXPECT_EQ(series.scans[3].name, "bead-gain-550");
  for (const auto& plan : series.scans) EXPECT_EQ(plan.hardware_profile, kSource + "/config/hardware/sim.yaml");
  // One plan through the same door is a series of one, not a list.
  const PlanSeries single = parse_submitted_series(example_plan(), "request body", policy());
  EXPECT_FALSE(single.is_list);
  ASSERT_EQ(single.scans.size(), 1u);
  EXPECT_EQ(single.name, "bead-single-pass");
  // The single-plan entry point says what a list is instead of "scans is not a known key".
  EXPECT_THAT(refusal(text), HasSubstr("scans makes this a series of scans"));
}

TEST(PlanIntake, EveryEntryOfASeriesIsCheckedAtItsOwnKeys) {
  const std::string shared = "name: s\nhardware: ../hardware/sim.yaml\n"
                             "stack: {start_um: 0, step_um: 0.5, slices: 4}\n"
                             "channels: [{name: red, dye: Texas Red, laser_power_pct: 50, gain: 500, exposure_us: 100}]\n"
                             "scans:\n  - name: a\n";
  EXPECT_EQ(series_refusal(shared), "");
  EXPECT_THAT(series_refusal(shared + "  - name: b\n    hardware: ../hardware/other.yaml\n"),
              HasSubstr("request body:8:15: scans[1].hardware names"));
  EXPECT_THAT(series_refusal(shared + "  - name: b\n    dyes: /etc/passwd\n"),
              HasSubstr("request body:8:11: scans[1].dyes must name a dye library inside"));
  EXPECT_THAT(series_refusal(shared + "  - name: b\n    channels: [{name: red, gain: lots}]\n"),
              HasSubstr("scans[1].channels[0].gain"));
  EXPECT_THAT(series_refusal(shared + "  - name: a\n"), HasSubstr("repeats scan name 'a'"));
  std::string elsewhere = shared;
  elsewhere.replace(elsewhere.find("../hardware/sim.yaml"), 20, "../hardware/other.yaml");
  EXPECT_THAT(series_refusal(elsewhere), HasSubstr("request body:2:11: hardware names"));
  EXPECT_THAT(series_refusal("name: s\nscans: []\n"), HasSubstr("scans must list at least one scan"));
  EXPECT_THAT(series_refusal("scans: 3\n"), HasSubstr("request body:1:"));
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
