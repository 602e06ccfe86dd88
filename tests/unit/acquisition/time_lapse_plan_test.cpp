// `time:` in a plan: points or a duration, and mistakes named at
// file:line:column (an interval shorter than the stack says by how much).
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/acquisition/plan/schedule.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

// 20 slices of a 512 x 512 frame at 8 us: about 2.1 s per frame with its flyback, 42 s a stack.
std::string with_time(const std::string& line) {
  return "name: t\n"
         "hardware: " +
         kConfig +
         "/hardware/sim.yaml\n"
         "dyes: " +
         kConfig +
         "/dyes.yaml\n"
         "stack: {start_um: 0, step_um: 0.5, slices: 20}\n"
         "detector: {format: mono8}\n"
         "channels:\n"
         "  - {name: green, dye: CMFDA, laser_power_pct: 10, gain: 500, pixel_dwell_us: 8, "
         "measure: {iso: 40}}\n" +
         line;  // line 8
}

std::string error_of(const std::string& text) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("p.yaml", text);
  try {
    load_plan(file);
  } catch (const pinhole::drivers::ConfigError& e) {
    return std::string(e.what()).substr(file.string().size());
  }
  return "no error";
}

ScanPlan plan_of(const std::string& text) {
  pinhole::test::TempDir dir;
  return load_plan(dir.write("p.yaml", text));
}

TEST(TimeLapsePlan, PointsOrADurationOfWholeIntervals) {
  const ScanPlan by_points = plan_of(with_time("time: {interval_s: 60, points: 40}\n"));
  ASSERT_TRUE(by_points.time);
  EXPECT_EQ(by_points.time->points, 40);
  EXPECT_DOUBLE_EQ(by_points.time->interval_s, 60.0);
  EXPECT_DOUBLE_EQ(by_points.time->duration_s(), 2340.0);
  const ScanPlan by_duration = plan_of(with_time("time: {interval_s: 60, duration_s: 1200}\n"));
  EXPECT_EQ(by_duration.time->points, 21);
  EXPECT_FALSE(plan_of(with_time("")).time);
}

TEST(TimeLapsePlan, TheShippedExampleIsATwentyMinuteSeries) {
  const ScanPlan plan = load_plan(kConfig + "/scans/chondrocyte-osmotic-timelapse.yaml");
  ASSERT_TRUE(plan.time);
  EXPECT_DOUBLE_EQ(plan.time->duration_s(), 1200.0);
  EXPECT_LT(estimate(plan, build_schedule(plan)).duration_s, plan.time->interval_s);
}

TEST(TimeLapsePlan, AnIntervalShorterThanTheStackSaysByHowMuch) {
  const ScanPlan plan = plan_of(with_time(""));
  const double stack_s = estimate(plan, build_schedule(plan)).duration_s;
  ASSERT_GT(stack_s, 30.0);
  const std::string e = error_of(with_time("time: {interval_s: 30, points: 5}\n"));
  EXPECT_THAT(e, HasSubstr(":8:20: time.interval_s is shorter than one stack"));
  EXPECT_THAT(e, HasSubstr(fmt::format("the stack takes {:.2f} s", stack_s)));
  EXPECT_THAT(e, HasSubstr(fmt::format("{:.2f} s more than the interval of 30 s", stack_s - 30.0)));
  EXPECT_EQ(error_of(with_time(fmt::format("time: {{interval_s: {:.1f}, points: 5}}\n",
                                           std::ceil(stack_s * 10) / 10))),
            "no error");
}

TEST(TimeLapsePlan, BadSectionsAreRefusedAtTheirKey) {
  EXPECT_THAT(error_of(with_time("time: {interval_s: 60}\n")),
              HasSubstr(":8:7: time needs exactly one of points (how many stacks) or duration_s"));
  EXPECT_THAT(error_of(with_time("time: {interval_s: 60, points: 4, duration_s: 90}\n")),
              HasSubstr(":8:7: time needs exactly one of points"));
  EXPECT_THAT(error_of(with_time("time: {interval_s: 60, points: 1}\n")),
              HasSubstr(":8:32: time.points must be between 2 and 100000 (got 1)"));
  EXPECT_THAT(error_of(with_time("time: {interval_s: 60, duration_s: 100}\n")),
              HasSubstr(":8:36: time.duration_s must be a whole number of intervals of 60 s (got "
                        "100 s, 1.667 intervals)"));
  EXPECT_THAT(error_of(with_time("time: {points: 4}\n")),
              HasSubstr(":8:7: time.interval_s is required"));
  EXPECT_THAT(error_of(with_time("time: {interval_s: -3, points: 4}\n")),
              HasSubstr(":8:20: time.interval_s"));
  EXPECT_THAT(error_of(with_time("time: {interval_s: 60, points: 4, every: 2}\n")),
              HasSubstr(":8:35: time.every is not a known key (expected one of: interval_s, "
                        "points, duration_s)"));
  EXPECT_THAT(error_of(with_time("time: 30\n")), HasSubstr(":8:7: time must be a map"));
}

}  // namespace
