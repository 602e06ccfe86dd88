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

}  // namespace
}  // namespace pinhole::acquisition::daemon
