// Scan plans: the shipped examples validate, and every kind of bad plan gives one
// error with file:line:column, the key path and what was expected.
#include "pinhole/acquisition/plan/scan_plan.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "temp_file.hpp"

using namespace pinhole::acquisition;
using pinhole::drivers::ConfigError;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

// A valid plan whose lines the tests below replace one at a time.
std::string plan_text(const std::string& stack_extra = "", const std::string& channel_extra = "") {
  return "name: t\n"                                   // 1
         "hardware: " + kConfig + "/hardware/sim.yaml\n"  // 2
         "dyes: " + kConfig + "/dyes.yaml\n"          // 3
         "stack:\n"                                    // 4
         "  start_um: 0\n"                             // 5
         "  step_um: 0.1311\n"                         // 6
         "  slices: 140\n"                             // 7
         "  passes: 2\n" +                             // 8
         stack_extra +                                 // 9...
         "channels:\n"
         "  - name: red\n"
         "    dye: Texas Red\n"
         "    laser_power_pct: 20\n"
         "    gain: 700\n"
         "    pixel_dwell_us: 2\n" +
         channel_extra;
}

std::string error_of(const std::string& text) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("plan.yaml", text);
  try {
    load_plan(file);
  } catch (const ConfigError& e) {
    // Report positions relative to the temp file's name so expectations stay readable.
    std::string message = e.what();
    return message.substr(file.string().size());
  }
  return "no error";
}

TEST(ScanPlan, DualPassDemoPlanIsTwoInterleavedPassesOf70) {
  const ScanPlan plan = load_plan(kConfig + "/scans/bead-dual-pass.yaml");
  EXPECT_EQ(plan.grid.slices, 140);
  EXPECT_EQ(plan.passes.count, 2);
  const auto pass0 = plan.passes.grid_indices(0, plan.grid.slices);
  const auto pass1 = plan.passes.grid_indices(1, plan.grid.slices);
  ASSERT_EQ(pass0.size(), 70u);
  ASSERT_EQ(pass1.size(), 70u);
  EXPECT_EQ(pass0.front(), 0);
  EXPECT_EQ(pass0.back(), 138);
  EXPECT_EQ(pass1.front(), 1);
  EXPECT_NEAR(plan.grid.z_um(pass1[0]) - plan.grid.z_um(pass0[0]), 0.1311, 1e-12);
  EXPECT_NEAR(plan.grid.z_um(pass0[1]) - plan.grid.z_um(pass0[0]), 0.2622, 1e-12);
  ASSERT_EQ(plan.channels.size(), 1u);
  EXPECT_EQ(plan.channels[0].dye.name, "Texas Red");
  EXPECT_TRUE(plan.channels[0].measure);
  EXPECT_FALSE(plan.channels[0].measure_settings.iso.has_value());  // auto
}

TEST(ScanPlan, GridFormsAgree) {
  pinhole::test::TempDir dir;
  auto with_stack = [&](const std::string& stack) {
    std::string text = plan_text();
    const auto begin = text.find("  start_um");
    const auto end = text.find("  passes");
    text.replace(begin, end - begin, stack);
    return load_plan(dir.write("p.yaml", text)).grid;
  };
  const ZGrid a = with_stack("  start_um: 1\n  step_um: 0.5\n  slices: 5\n");
  const ZGrid b = with_stack("  start_um: 1\n  step_um: 0.5\n  stop_um: 3\n");
  const ZGrid c = with_stack("  centre_um: 2\n  range_um: 2\n  slices: 5\n");
  for (const ZGrid& g : {a, b, c}) {
    EXPECT_EQ(g.slices, 5);
    EXPECT_NEAR(g.start_um, 1.0, 1e-12);
    EXPECT_NEAR(g.step_um, 0.5, 1e-12);
  }
}

TEST(ScanPlan, AlternatingPassesReverseEveryOtherPass) {
  PassPlan passes{2, PassDirection::Alternating};
  EXPECT_EQ(passes.grid_indices(0, 6), (std::vector<int>{0, 2, 4}));
  EXPECT_EQ(passes.grid_indices(1, 6), (std::vector<int>{5, 3, 1}));
}

TEST(ScanPlan, UnknownKey) {
  EXPECT_THAT(error_of(plan_text("  stepum: 0.1\n")),
              HasSubstr(":9:3: stack.stepum is not a known key (expected one of: start_um, "));
}

TEST(ScanPlan, WrongType) {
  std::string text = plan_text();
  text.replace(text.find("slices: 140"), 11, "slices: lots");
  EXPECT_EQ(error_of(text), ":7:11: stack.slices must be an integer (got 'lots')");
}

TEST(ScanPlan, MissingRequiredField) {
  std::string text = plan_text();
  text.erase(text.find("    gain: 700\n"), 14);
  EXPECT_THAT(error_of(text), HasSubstr("channels[0].gain is required"));
  std::string timing = plan_text();
  const std::size_t dwell = timing.find("    pixel_dwell_us:");
  timing.erase(dwell, timing.find('\n', dwell) + 1 - dwell);
  EXPECT_THAT(error_of(timing),
              HasSubstr("channels[0] needs exposure_us (a camera's time per frame) or pixel_dwell_us"));
}

TEST(ScanPlan, OutOfRange) {
  std::string text = plan_text();
  text.replace(text.find("step_um: 0.1311"), 15, "step_um: -0.2");
  EXPECT_THAT(error_of(text), ::testing::StartsWith(":6:12: stack.step_um must be > 0 (got -0.2): "));
  EXPECT_THAT(error_of(plan_text("", "    offset: 1e6\n")),
              HasSubstr("channels[0].offset must be between -65535 and 65535 (got 1e6)"));
  std::string power = plan_text();
  power.replace(power.find("laser_power_pct: 20"), 19, "laser_power_pct: 120");
  EXPECT_THAT(error_of(power), HasSubstr("channels[0].laser_power_pct must be between 0 and 100 (got 120)"));
}

TEST(ScanPlan, InconsistentValues) {
  EXPECT_THAT(error_of(plan_text("", "    emission_nm: [500, 550]\n")),
              HasSubstr("channels[0].emission_nm must lie above the laser line (561 nm)"));
  EXPECT_THAT(error_of(plan_text("", "    exposure_us: 100\n")),
              HasSubstr("channels[0].pixel_dwell_us cannot be combined with exposure_us"));
  EXPECT_THAT(error_of(plan_text("  stop_um: 10\n")),
              HasSubstr(":5:3: stack needs exactly one of stop_um or slices"));
  std::string passes = plan_text();
  passes.replace(passes.find("passes: 2"), 9, "passes: 200");
  EXPECT_THAT(error_of(passes), HasSubstr(":8:11: stack.passes must be between 1 and the number of slices (140)"));
  std::string twice = plan_text("", "  - name: red\n    dye: CMFDA\n    laser_power_pct: 5\n    gain: 1\n    exposure_us: 5\n");
  EXPECT_THAT(error_of(twice), HasSubstr("channels[1].name repeats channel name 'red'"));
}

TEST(ScanPlan, UnknownDyeListsTheLibrary) {
  std::string text = plan_text();
  text.replace(text.find("dye: Texas Red"), 14, "dye: Texas Blue");
  EXPECT_THAT(error_of(text), HasSubstr(":11:10: channels[0].dye names an unknown dye 'Texas Blue' (known: "));
}

TEST(ScanPlan, MeasureSettingsAreChecked) {
  EXPECT_THAT(error_of(plan_text("", "    measure: {iso: high}\n")),
              HasSubstr("channels[0].measure.iso must be 'auto' (estimated from the stack) or a number between 0 "
                        "and 65535 (got 'high')"));
  EXPECT_THAT(error_of(plan_text("", "    measure: {vertices: cubic}\n")),
              HasSubstr("channels[0].measure.vertices must be one of exact, midpoint (got 'cubic')"));
  EXPECT_THAT(error_of(plan_text("", "    measure: {threads: 0}\n")),
              HasSubstr("channels[0].measure.threads must be between 1 and 64 (got 0)"));
  EXPECT_THAT(error_of(plan_text("", "    measure: {threads: 1.5}\n")), HasSubstr("channels[0].measure.threads"));
}

TEST(ScanPlan, MeasureThreads) {
  pinhole::test::TempDir dir;
  EXPECT_EQ(load_plan(dir.write("one.yaml", plan_text())).channels[0].measure_settings.threads, 1);
  const auto file = dir.write("two.yaml", plan_text("", "    measure: {threads: 2}\n"));
  EXPECT_EQ(load_plan(file).channels[0].measure_settings.threads, 2);
}

TEST(ScanPlan, MeasureLocalOperator) {
  pinhole::test::TempDir dir;
  EXPECT_FALSE(load_plan(dir.write("none.yaml", plan_text("", "    measure: {}\n"))).channels[0].local_operator);
  const auto flow = load_plan(dir.write("flow.yaml", plan_text("", "    measure: {local_operator: opening:5}\n")));
  ASSERT_TRUE(flow.channels[0].local_operator);
  EXPECT_EQ(*flow.channels[0].local_operator,
            (pinhole::processing::LocalOperator{pinhole::processing::LocalOperatorKind::Opening, 5}));
  const auto block = load_plan(dir.write("block.yaml", plan_text("", "    measure:\n      local_operator: median\n")));
  EXPECT_EQ(*block.channels[0].local_operator, pinhole::processing::LocalOperator{});
  // Line 15 is the measure line, column 31 where the value starts.
  EXPECT_THAT(error_of(plan_text("", "    measure: {local_operator: median:4}\n")),
              HasSubstr(":15:31: channels[0].measure.local_operator 'median:4': the size must be an odd number"));
  EXPECT_THAT(error_of(plan_text("", "    measure: {local_operator: blur}\n")),
              HasSubstr("channels[0].measure.local_operator 'blur': unknown local operator 'blur' (known: mean,"));
  EXPECT_THAT(error_of(plan_text("", "    measure: {local_operator: [median, 3]}\n")),
              HasSubstr("channels[0].measure.local_operator must be NAME or NAME:SIZE, e.g. median:3"));
}

TEST(ScanPlan, UnsafeNameIsRefused) {
  std::string text = plan_text();
  text.replace(0, 7, "name: ../../etc/x\n");
  EXPECT_THAT(error_of(text), HasSubstr(":1:7: name must be a plain file-name-safe name"));
}

TEST(ScanPlan, SyntaxErrorHasPosition) {
  EXPECT_THAT(error_of("name: t\nstack: {start_um: 0\n"), HasSubstr("invalid YAML"));
}

}  // namespace
