// `chondron: {cell, capsule}` in a plan: both must be measured channels of the
// plan, and different ones; mistakes name file:line:column.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

std::string with_chondron(const std::string& line) {
  return "name: t\n"
         "hardware: " + kConfig + "/hardware/sim.yaml\n"
         "dyes: " + kConfig + "/dyes.yaml\n"
         "stack: {start_um: 0, step_um: 0.5, slices: 4}\n"
         "channels:\n"
         "  - {name: green, dye: CMFDA, laser_power_pct: 10, gain: 500, pixel_dwell_us: 2, measure: {iso: 40}}\n"
         "  - {name: red, dye: Texas Red, laser_power_pct: 10, gain: 500, pixel_dwell_us: 2, measure: {iso: 40}}\n"
         "  - {name: far, dye: Texas Red, laser_power_pct: 10, gain: 500, pixel_dwell_us: 2}\n" +  // 8
         line;                                                                                    // 9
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

TEST(ChondronPlan, ShippedPlanNamesItsCellAndCapsuleChannels) {
  const ScanPlan plan = load_plan(kConfig + "/scans/chondron-two-channel.yaml");
  ASSERT_TRUE(plan.chondron.has_value());
  EXPECT_EQ(plan.chondron->cell, "green");
  EXPECT_EQ(plan.chondron->capsule, "red");
  EXPECT_FALSE(load_plan(kConfig + "/scans/bead-layered-two-channel.yaml").chondron.has_value());
}

TEST(ChondronPlan, RolesMustBeTwoMeasuredChannelsOfThePlan) {
  pinhole::test::TempDir dir;
  const ScanPlan ok = load_plan(dir.write("p.yaml", with_chondron("chondron: {cell: green, capsule: red}\n")));
  ASSERT_TRUE(ok.chondron);
  EXPECT_EQ(ok.chondron->capsule, "red");
  EXPECT_EQ(error_of(with_chondron("chondron: {cell: blue, capsule: red}\n")),
            ":9:18: chondron.cell names no channel of this plan (channels: green, red, far)");
  EXPECT_EQ(error_of(with_chondron("chondron: {cell: green, capsule: far}\n")),
            ":9:34: chondron.capsule names channel 'far', which is not measured (give it measure:)");
  EXPECT_EQ(error_of(with_chondron("chondron: {cell: red, capsule: red}\n")),
            ":9:32: chondron.capsule must be another channel than cell");
  EXPECT_THAT(error_of(with_chondron("chondron: {cell: green}\n")), HasSubstr(":9:11: chondron.capsule is required"));
  EXPECT_THAT(error_of(with_chondron("chondron: {cell: green, capsule: red, matrix: far}\n")),
              HasSubstr(":9:39: chondron.matrix is not a known key (expected one of: cell, capsule, unmixing, bleach_normalisation)"));
}

}  // namespace
