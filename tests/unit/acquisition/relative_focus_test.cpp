// z ranges relative to the focus: parsed and checked like every grid, anchored
// by the engine at the stage position the scan starts from, on the simulator.
#include <cmath>
#include <mutex>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/acquisition/plan/schedule.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using pinhole::drivers::ConfigError;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

std::string plan_text(const std::string& stack) {
  return "name: t\n"
         "hardware: " + kConfig + "/hardware/sim.yaml\n"
         "dyes: " + kConfig + "/dyes.yaml\n"
         "stack:\n" + stack +  // line 5...
         "detector: {format: mono8, roi: {x: 192, y: 192, width: 128, height: 128}}\n"
         "channels:\n"
         "  - name: red\n"
         "    dye: Texas Red\n"
         "    laser_power_pct: 100\n"
         "    gain: 500\n"
         "    offset: 8\n"
         "    pixel_dwell_us: 4\n"
         "    measure: {iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}\n";
}

ScanPlan plan_of(const std::string& stack) {
  pinhole::test::TempDir dir;
  return load_plan(dir.write("p.yaml", plan_text(stack)));
}

std::string error_of(const std::string& stack) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("p.yaml", plan_text(stack));
  try {
    load_plan(file);
  } catch (const ConfigError& e) {
    return std::string(e.what()).substr(file.string().size());
  }
  return "no error";
}

TEST(RelativeGrid, StartStopStepAndCentreRangeFormsAreOffsetsFromTheFocus) {
  const ZGrid a = plan_of("  relative_to: focus\n  start_um: -7\n  stop_um: 7\n  step_um: 0.2\n").grid;
  EXPECT_TRUE(a.relative_to_focus);
  EXPECT_EQ(a.slices, 71);
  EXPECT_DOUBLE_EQ(a.start_um, -7);
  const ZGrid b = plan_of("  relative_to: focus\n  range_um: 14\n  slices: 71\n").grid;
  EXPECT_TRUE(b.relative_to_focus);
  EXPECT_DOUBLE_EQ(b.start_um, -7) << "without centre_um a relative range is centred on the focus";
  EXPECT_NEAR(b.step_um, 0.2, 1e-12);
  const ZGrid c = plan_of("  relative_to: focus\n  centre_um: 2\n  range_um: 14\n  slices: 71\n").grid;
  EXPECT_DOUBLE_EQ(c.start_um, -5);
  const ZGrid absolute = plan_of("  start_um: 1\n  step_um: 0.5\n  slices: 4\n").grid;
  EXPECT_FALSE(absolute.relative_to_focus);

  const ZGrid anchored = a.anchored_at(30.0);
  EXPECT_FALSE(anchored.relative_to_focus);
  EXPECT_DOUBLE_EQ(anchored.start_um, 23.0);
  EXPECT_DOUBLE_EQ(anchored.stop_um(), 37.0);
  EXPECT_DOUBLE_EQ(absolute.anchored_at(30.0).start_um, 1.0) << "an absolute grid stays where it is";
}

TEST(RelativeGrid, BadValuesNameTheirPosition) {
  EXPECT_EQ(error_of("  relative_to: here\n  start_um: 0\n  step_um: 1\n  slices: 3\n"),
            ":5:16: stack.relative_to must be one of absolute, focus (got 'here')");
  EXPECT_EQ(error_of("  relative_to: focus\n  range_um: 4\n  step_um: 1\n  slices: 3\n"),
            ":7:12: stack.step_um cannot be combined with centre_um or range_um (give centre_um, range_um, slices)");
  EXPECT_EQ(error_of("  range_um: 4\n  slices: 3\n"), ":5:3: stack.start_um is required")
      << "an absolute range needs its centre";
  EXPECT_EQ(error_of("  relative_to: focus\n  start_um: 2\n  stop_um: -2\n  step_um: 1\n"),
            ":7:12: stack.stop_um must be >= start_um (2)");
}

TEST(RelativeGrid, ScheduleOnAnAnchoredGridIsTheWrittenOneShifted) {
  const ScanPlan plan = plan_of("  relative_to: focus\n  start_um: -1\n  step_um: 0.5\n  slices: 6\n  passes: 2\n");
  const auto written = build_schedule(plan);
  const auto anchored = build_schedule(plan, plan.grid.anchored_at(10.0));
  ASSERT_EQ(written.size(), anchored.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    EXPECT_EQ(written[i].grid_index, anchored[i].grid_index);
    EXPECT_DOUBLE_EQ(anchored[i].z_um, written[i].z_um + 10.0);
  }
}

class CommandedZ final : public FrameSink {
 public:
  std::string name() const override { return "commanded-z"; }
  void consume(const FramePtr& f) override {
    std::lock_guard lock(mutex);
    z.push_back(f->meta.z_commanded_um);
  }
  std::mutex mutex;
  std::vector<double> z;
};

struct FocusedRun {
  ScanResult result;
  std::vector<double> commanded;
  double stage_after_um = 0;
};

// The plan on the simulator, with the stage first focused at `focus_um`.
FocusedRun run_focused_at(const ScanPlan& plan, double focus_um, const std::filesystem::path& out) {
  Instrument instrument = open_instrument_for(plan, default_registry());
  instrument.stage->move_to(focus_um);
  while (instrument.stage->is_moving()) instrument.clock->sleep_for_s(0.001);
  auto sink = std::make_shared<CommandedZ>();
  ScanOptions options;
  options.out_dir = out;
  options.extra_sinks.push_back({sink, DeliveryPolicy::Lossless, 256});
  ScanControl control;
  FocusedRun run;
  run.result = run_scan(plan, instrument, options, control);
  run.commanded = sink->z;
  run.stage_after_um = instrument.stage->position_um();
  return run;
}

// Centred on the focus, 19 um deep: the whole 15 um bead (centre z 9.2 um) only
// when the microscopist focused near its middle.
const char* kCentredStack = "  relative_to: focus\n  range_um: 19\n  slices: 39\n  settle: {time_ms: 2}\n";

TEST(RelativeGrid, SimulatedScanFollowsTheFocusAndReturnsThere) {
  pinhole::test::TempDir dir;
  const ScanPlan plan = plan_of(kCentredStack);
  const FocusedRun focused = run_focused_at(plan, 9.2, dir.path() / "focused");
  ASSERT_EQ(focused.result.outcome.state, ScanState::Completed) << focused.result.outcome.reason;
  ASSERT_TRUE(focused.result.outcome.focus_um.has_value());
  EXPECT_NEAR(*focused.result.outcome.focus_um, 9.2, 0.01);  // the read-back: position noise 0.002 um
  ASSERT_EQ(focused.commanded.size(), 39u);
  EXPECT_NEAR(focused.commanded.front(), *focused.result.outcome.focus_um - 9.5, 1e-9);
  EXPECT_NEAR(focused.commanded.back(), *focused.result.outcome.focus_um + 9.5, 1e-9);
  EXPECT_NEAR(focused.stage_after_um, 9.2, 0.05) << "a relative scan leaves the stage at the focus";
  const auto& grid = focused.result.report["scan"]["grid"];
  EXPECT_EQ(grid["relative_to"], "focus");
  EXPECT_NEAR(grid["start_um"].get<double>(), *focused.result.outcome.focus_um - 9.5, 1e-9);

  // Focused at the middle of the bead: all of it, measured against truth.
  const auto& objects = focused.result.report["objects"];
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_FALSE(objects[0]["touches_border"].get<bool>());
  ASSERT_EQ(focused.result.report["error_pct"].size(), 1u);
  EXPECT_LT(std::abs(focused.result.report["error_pct"][0]["volume"].get<double>()), 2.0);

  // The same plan focused on the coverslip (z 0) reaches only 9.5 um: the grid moved
  // with the focus, so the bead (z 1.7 to 16.7 um) is cut by the top of the stack.
  const FocusedRun low = run_focused_at(plan, 0.0, dir.path() / "low");
  ASSERT_EQ(low.result.outcome.state, ScanState::Completed) << low.result.outcome.reason;
  EXPECT_NEAR(low.commanded.front(), *low.result.outcome.focus_um - 9.5, 1e-9);
  const auto& cut = low.result.report["objects"];
  ASSERT_GE(cut.size(), 1u);
  EXPECT_TRUE(cut[0]["touches_border"].get<bool>());
}

TEST(RelativeGrid, ARelativeRangeOutsideTheTravelIsRefusedBeforeAnyFrame) {
  pinhole::test::TempDir dir;
  const ScanPlan plan = plan_of(kCentredStack);
  // config/hardware/sim.yaml: travel [-100, 100] um; focused at 95 the stack would reach 104.5.
  const FocusedRun run = run_focused_at(plan, 95.0, dir.path());
  EXPECT_EQ(run.result.outcome.state, ScanState::Failed);
  EXPECT_THAT(run.result.outcome.reason, HasSubstr("outside the travel"));
  EXPECT_TRUE(run.commanded.empty());
}

}  // namespace
