// `pinhole calibrate bleedthrough` and `pinhole measure --unmix/--bleach-passes`
// through the binary: single-stain beads simulated with the argon plan give
// the matrix shipped beside it, and bad input is refused with exit 2 and one
// message naming the file and what is wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;
const std::string kPlan = kSource + "/config/scans/chondron-argon.yaml";

std::string simulate(const pinhole::test::TempDir& dir, const std::string& specimen) {
  const std::string out = (dir.path() / (specimen + ".ome.tif")).string();
  const auto r = run_command(kPinhole + " simulate " + kSource + "/config/specimens/" + specimen +
                             ".yaml --plan " + kPlan + " --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

TEST(CalibrateCli, SingleStainBeadsGiveTheShippedMatrixAndMeasureUsesIt) {
  pinhole::test::TempDir dir;
  const std::string cmfda = simulate(dir, "bead-cmfda"),
                    texas_red = simulate(dir, "bead-texas-red");
  const std::string matrix = (dir.path() / "m.yaml").string();
  const auto r =
      run_command(kPinhole + " calibrate bleedthrough --channels green,red " + cmfda + " " +
                  texas_red + " --dyes 'CMFDA,Texas Red' --out " + matrix + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json m = json::parse(r.out);
  // config/calibration/argon-bleedthrough.yaml, made by this command: red sees 39 % of CMFDA, green
  // 0.8 % of Texas Red.
  EXPECT_NEAR(m["mixing"][1][0].get<double>(), 0.390, 0.01);
  EXPECT_NEAR(m["mixing"][0][1].get<double>(), 0.0082, 0.001);
  EXPECT_LT(m["standard_error"][1][0].get<double>(), 0.002);
  EXPECT_EQ(m["channels"], json::parse(R"(["green", "red"])"));

  // The CMFDA bead unmixed: its red channel holds (almost) nothing any more.
  // Raw: without the record, which says the scan unmixed with the plan's matrix.
  const auto raw = run_command(kPinhole + " measure " + cmfda +
                               " --channel red --iso 40 --no-stack-settings --json");
  const auto unmixed = run_command(kPinhole + " measure " + cmfda +
                                   " --channel red --iso 40 --unmix " + matrix + " --json");
  const auto as_scanned = run_command(kPinhole + " measure " + cmfda + " --channel red --iso 40 --json");
  ASSERT_EQ(raw.exit_code, 0) << raw.err;
  ASSERT_EQ(unmixed.exit_code, 0) << unmixed.err;
  ASSERT_EQ(as_scanned.exit_code, 0) << as_scanned.err;
  EXPECT_EQ(json::parse(raw.out)["objects"].size(),
            1u);  // 39 % of the bead's green level, above 40
  EXPECT_EQ(json::parse(unmixed.out)["objects"].size(), 0u);
  EXPECT_TRUE(json::parse(unmixed.out)["corrections"].contains("unmixing"));
  EXPECT_EQ(json::parse(as_scanned.out)["objects"].size(), 0u);
  EXPECT_TRUE(json::parse(as_scanned.out)["corrections"].contains("unmixing"));
}

TEST(CalibrateCli, RefusesBadInputWithExitTwoAndTheFile) {
  pinhole::test::TempDir dir;
  const std::string cmfda = simulate(dir, "bead-cmfda");
  const std::string out = (dir.path() / "m.yaml").string();
  auto r = run_command(kPinhole + " calibrate bleedthrough --channels green,blue " + cmfda + " " +
                       cmfda + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(cmfda + ": has no channel named blue (its channels: green, red)"));
  r = run_command(kPinhole + " calibrate bleedthrough --channels green,red " + cmfda + " " + cmfda +
                  " --out " + out);
  EXPECT_EQ(r.exit_code, 2);  // the same dye twice: the channels cannot separate it
  EXPECT_THAT(r.err, HasSubstr("near-singular"));
  r = run_command(kPinhole + " calibrate bleedthrough --channels green " + cmfda + " " + cmfda +
                  " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--channels green: must be two names"));

  const auto bad = dir.write(
      "bad.yaml", "kind: bleedthrough-matrix\nchannels: [green, red]\nmixing: [[1, 0.2]]\n");
  r = run_command(kPinhole + " measure " + cmfda + " --unmix " + bad.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(bad.string() + ":3:9: mixing must be a 2 x 2 matrix"));
  const auto other =
      dir.write("other.yaml",
                "kind: bleedthrough-matrix\nchannels: [green, cy5]\nmixing: [[1, 0], [0, 1]]\n");
  r = run_command(kPinhole + " measure " + cmfda + " --unmix " + other.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("the matrix names channel cy5, which " + cmfda + " does not have"));
  r = run_command(kPinhole + " measure " + cmfda + " --bleach-passes 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--bleach-passes 1: must be 2 or more"));
}

}  // namespace
