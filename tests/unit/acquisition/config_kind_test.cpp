// `pinhole validate`: every shipped config validates; bad ones name file:line:column.
#include "pinhole/acquisition/config_kind.hpp"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/drivers/config_node.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using ::testing::HasSubstr;

namespace {

const std::filesystem::path kConfig = std::filesystem::path(PINHOLE_SOURCE_DIR) / "config";

TEST(ValidateConfig, EveryShippedConfigIsValid) {
  int checked = 0;
  for (const char* dir : {"scans", "hardware", "specimens"}) {
    for (const auto& entry : std::filesystem::directory_iterator(kConfig / dir)) {
      if (entry.path().extension() != ".yaml") continue;
      EXPECT_NO_THROW(validate_config_file(entry.path())) << entry.path();
      ++checked;
    }
  }
  EXPECT_EQ(validate_config_file(kConfig / "dyes.yaml"), ConfigKind::DyeLibrary);
  EXPECT_EQ(validate_config_file(kConfig / "hardware/sim.yaml"), ConfigKind::HardwareProfile);
  EXPECT_EQ(validate_config_file(kConfig / "scans/bead-dual-pass.yaml"), ConfigKind::ScanPlan);
  EXPECT_EQ(validate_config_file(kConfig / "specimens/bead.yaml"), ConfigKind::Specimen);
  EXPECT_GE(checked, 3);
}

std::string error_of(const std::filesystem::path& file) {
  try {
    validate_config_file(file);
  } catch (const pinhole::drivers::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ValidateConfig, UnknownDriverInAProfile) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("hw.yaml",
                              "name: x\npixel_um: 0.2\nstage: {driver: prior}\n"
                              "detector: {driver: sim}\nlight_path: {driver: sim}\n");
  EXPECT_THAT(error_of(file), HasSubstr("hw.yaml:3:17: stage.driver names an unknown driver 'prior'"));
}

TEST(ValidateConfig, PlanWithAMissingHardwareProfile) {
  pinhole::test::TempDir dir;
  const auto file = dir.write(
      "p.yaml", "name: p\nhardware: nowhere.yaml\ndyes: " + (kConfig / "dyes.yaml").string() +
                    "\nstack: {start_um: 0, step_um: 1, slices: 2}\n"
                    "channels:\n  - {name: a, dye: CMFDA, laser_power_pct: 5, gain: 1, exposure_us: 5}\n");
  EXPECT_THAT(error_of(file), HasSubstr("p.yaml:2:11: hardware cannot read hardware profile"));
}

TEST(ValidateConfig, SpecimenWithAnUnknownDye) {
  pinhole::test::TempDir dir;
  std::filesystem::create_directory(dir.path() / "specimens");
  std::filesystem::copy_file(kConfig / "dyes.yaml", dir.path() / "dyes.yaml");
  const auto file = dir.write("specimens/s.yaml",
                              "name: s\nobjects:\n  - type: bead\n    name: b\n    centre_um: [5, 5, 5]\n"
                              "    diameter_um: 4\n    dyes: [Nile Blue]\n");
  EXPECT_THAT(error_of(file), HasSubstr("s.yaml:7:"));
  EXPECT_THAT(error_of(file), HasSubstr("Nile Blue"));
  // Without a dye library beside its folder, it says where it looked.
  pinhole::test::TempDir lone;
  const auto orphan = lone.write("s.yaml", "name: s\nobjects: []\n");
  EXPECT_THAT(error_of(orphan), HasSubstr("s.yaml:2:10: objects belongs to a specimen"));
}

TEST(ValidateConfig, UnrecognisedFile) {
  pinhole::test::TempDir dir;
  EXPECT_THAT(error_of(dir.write("x.yaml", "colour: red\n")),
              HasSubstr("x.yaml:1:1: is not a scan plan"));
}

}  // namespace
