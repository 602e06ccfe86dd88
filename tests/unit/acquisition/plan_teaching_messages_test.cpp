// Messages that teach: a refused value says what would have been accepted,
// and the way to get what the plan seems to want.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using pinhole::drivers::ConfigError;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

std::string plan_text(const std::string& step, const std::string& measure) {
  return "name: t\n"
         "hardware: " +
         kConfig +
         "/hardware/sim.yaml\n"
         "dyes: " +
         kConfig +
         "/dyes.yaml\n"
         "stack: {start_um: 0, step_um: " +
         step +
         ", slices: 20}\n"
         "channels:\n"
         "  - {name: red, dye: Texas Red, laser_power_pct: 20, gain: 700, pixel_dwell_us: 2,\n"
         "     measure: " +
         measure + "}\n";
}

std::string error_of(const std::string& text) {
  pinhole::test::TempDir dir;
  try {
    load_plan(dir.write("plan.yaml", text));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PlanTeachingMessages, AWordForIsoNamesAutoBesideTheNumbers) {
  const std::string e = error_of(plan_text("0.5", "{iso: half}"));
  EXPECT_THAT(e, HasSubstr("plan.yaml:7:21: channels[0].measure.iso"));
  EXPECT_THAT(e, HasSubstr("'auto'"));
  EXPECT_THAT(e, HasSubstr("a number between 0 and 65535"));
  EXPECT_THAT(e, HasSubstr("(got 'half')"));
}

TEST(PlanTeachingMessages, ANegativeStepSaysHowToCoverZBelowTheStart) {
  const std::string e = error_of(plan_text("-0.5", "{iso: auto}"));
  EXPECT_THAT(e, HasSubstr("plan.yaml:4:31: stack.step_um must be > 0 (got -0.5)"));
  // The grid runs upward from start_um: the hint says to start at the bottom.
  EXPECT_THAT(e, HasSubstr("start_um"));
  EXPECT_THAT(e, HasSubstr("lowest z"));
  EXPECT_THAT(e, HasSubstr("direction: alternating"));
}

}  // namespace
