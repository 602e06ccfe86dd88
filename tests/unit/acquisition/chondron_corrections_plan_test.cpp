// `chondron: {unmixing: {matrix: FILE}, bleach_normalisation: true}` in a plan:
// a matrix file that is missing, of the wrong size, singular or for other
// channels is refused with one message naming the file and what is wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

std::string plan_text(const std::string& chondron, int passes = 2) {
  return "name: t\n"
         "hardware: " +
         kConfig +
         "/hardware/sim.yaml\n"
         "dyes: " +
         kConfig +
         "/dyes.yaml\n"
         "stack: {start_um: 0, step_um: 0.5, slices: 8, passes: " +
         std::to_string(passes) +
         "}\n"
         "channels:\n"
         "  - {name: green, dye: CMFDA, laser_power_pct: 10, gain: 500, pixel_dwell_us: 2, "
         "measure: {iso: 40}}\n"
         "  - {name: red, dye: Texas Red, laser_power_pct: 10, gain: 500, pixel_dwell_us: 2, "
         "measure: {iso: 40}}\n"
         "chondron: " +
         chondron + "\n";
}

const std::string kGood =
    "kind: bleedthrough-matrix\nchannels: [green, red]\ndyes: [CMFDA, Texas Red]\n"
    "mixing: [[1, 0.05], [0.3, 1]]\n";

std::string error_of(const pinhole::test::TempDir& dir, const std::string& matrix,
                     const std::string& chondron) {
  dir.write("m.yaml", matrix);
  try {
    load_plan(dir.write("p.yaml", plan_text(chondron)));
  } catch (const pinhole::drivers::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

const std::string kUnmix = "{cell: green, capsule: red, unmixing: {matrix: m.yaml}}";

TEST(ChondronCorrectionsPlan, ReadsTheMatrixAndTheBleachSwitch) {
  pinhole::test::TempDir dir;
  dir.write("m.yaml", kGood);
  const ScanPlan plan = load_plan(
      dir.write("p.yaml", plan_text("{cell: green, capsule: red, unmixing: {matrix: m.yaml}, "
                                    "bleach_normalisation: true}")));
  ASSERT_TRUE(plan.chondron && plan.chondron->unmixing);
  EXPECT_DOUBLE_EQ(plan.chondron->unmixing->matrix.m[1][0], 0.3);
  EXPECT_TRUE(plan.chondron->bleach_normalisation);
  EXPECT_TRUE(plan.chondron->corrected());
  // The shipped plan and its calibrated matrix.
  const ScanPlan argon = load_plan(kConfig + "/scans/chondron-argon.yaml");
  ASSERT_TRUE(argon.chondron && argon.chondron->unmixing);
  EXPECT_GT(argon.chondron->unmixing->matrix.m[1][0], 0.3);
}

TEST(ChondronCorrectionsPlan, RefusesBadMatricesNamingTheFile) {
  pinhole::test::TempDir dir;
  const std::string m = (dir.path() / "m.yaml").string();
  EXPECT_THAT(error_of(dir,
                       "kind: bleedthrough-matrix\nchannels: [green, red]\nmixing: [[1, 0, 0], [0, "
                       "1, 0], [0, 0, 1]]\n",
                       kUnmix),
              HasSubstr(m + ":3:9: mixing must be a 2 x 2 matrix"));
  EXPECT_THAT(
      error_of(dir, "kind: bleedthrough-matrix\nchannels: [green, red]\nmixing: [[1, 1], [1, 1]]\n",
               kUnmix),
      HasSubstr(m + ":3:9: mixing is refused: the matrix is singular"));
  EXPECT_THAT(
      error_of(
          dir,
          "kind: bleedthrough-matrix\nchannels: [green, red]\nmixing: [[1, 0.97], [0.97, 1]]\n",
          kUnmix),
      HasSubstr("near-singular"));
  EXPECT_THAT(
      error_of(dir,
               "kind: bleedthrough-matrix\nchannels: [green, red]\nmixing: [[1, 0.1], [0.1]]\n",
               kUnmix),
      HasSubstr("must be a row of 2 numbers (got 1)"));
  EXPECT_THAT(
      error_of(dir, "kind: bleedthrough-matrix\nchannels: [blue, red]\nmixing: [[1, 0], [0, 1]]\n",
               kUnmix),
      HasSubstr(m +
                ": the matrix is for channels blue and red, not for this plan's green and red"));
  EXPECT_THAT(
      error_of(dir,
               "kind: bleedthrough-matrix\nchannels: [green, red]\ndyes: [FITC, Texas "
               "Red]\nmixing: [[1, 0], [0, 1]]\n",
               kUnmix),
      HasSubstr("calibrated with FITC in channel green, which this plan images with CMFDA"));
  EXPECT_THAT(error_of(dir, "kind: psf\n", kUnmix),
              HasSubstr("kind must be 'bleedthrough-matrix'"));
  EXPECT_THAT(error_of(dir, kGood, "{cell: green, capsule: red, unmixing: {matrix: absent.yaml}}"),
              HasSubstr("absent.yaml: no such bleed-through matrix file"));
}

TEST(ChondronCorrectionsPlan, BleachNormalisationNeedsTwoPasses) {
  pinhole::test::TempDir dir;
  try {
    load_plan(dir.write("p.yaml",
                        plan_text("{cell: green, capsule: red, bleach_normalisation: true}", 1)));
    FAIL() << "accepted";
  } catch (const pinhole::drivers::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("chondron.bleach_normalisation needs stack.passes >= 2"));
  }
}

}  // namespace
