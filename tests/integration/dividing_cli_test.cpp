// `pinhole measure --method dividing-cubes` end to end on a simulated stack:
// the report schema with the method in its settings, the bead's volume near
// truth and its area about 1.5 times it, and options that do not apply refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;

// The 15 um bead (truth 1767.15 um3, 706.86 um2), 128 x 128 x 38 at 0.5 um steps.
class DividingCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new pinhole::test::TempDir();
    simulated_ =
        run_command(kPinhole + " simulate " + kSource + "/config/specimens/bead.yaml --plan " +
                    kSource + "/config/scans/bead-quick.yaml --out " + stack());
  }
  static void TearDownTestSuite() { delete dir_; }
  void SetUp() override { ASSERT_EQ(simulated_.exit_code, 0) << simulated_.err; }
  static std::string stack() { return (dir_->path() / "bead.ome.tif").string(); }
  static json measure(const std::string& options) {
    const auto r = run_command(kPinhole + " measure --json " + stack() + " " + options);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? json::parse(r.out) : json();
  }

  static pinhole::test::TempDir* dir_;
  static pinhole::test::CommandResult simulated_;
};
pinhole::test::TempDir* DividingCli::dir_ = nullptr;
pinhole::test::CommandResult DividingCli::simulated_;

TEST_F(DividingCli, MeasuresTheBeadAndRecordsTheMethod) {
  const json r = measure("--method dividing-cubes --min-cube 1/8");
  EXPECT_EQ(r["schema"], "pinhole.report/1");
  const json& s = r["settings"];
  EXPECT_EQ(s["method"], "dividing-cubes");
  EXPECT_EQ(s["min_cube_levels"], 3);
  EXPECT_EQ(s["min_cube_voxels"], 0.125);
  EXPECT_EQ(s["prefilter"], "none");
  EXPECT_TRUE(s["vertices"].is_null());
  EXPECT_EQ(s["iso_mode"], "auto");
  ASSERT_EQ(r["objects"].size(), 1u) << r["objects"].dump(2);
  const json& o = r["objects"][0];
  // The PSF's blur moves the raw half-maximum surface (no correction here): within 1 %.
  EXPECT_NEAR(o["volume_um3"].get<double>() / 1767.146, 1.0, 0.01);
  EXPECT_NEAR(o["area_um2"].get<double>() / 706.858, 1.5, 0.06);
  EXPECT_FALSE(o["touches_border"]);
  EXPECT_TRUE(o["closed"]);
  // The same auto level as marching cubes on the raw samples.
  const json marching = measure("--prefilter none");
  EXPECT_EQ(marching["settings"]["method"], "marching-cubes");
  EXPECT_EQ(marching["settings"]["iso"], s["iso"]);
  EXPECT_NEAR(o["volume_um3"].get<double>() / marching["objects"][0]["volume_um3"].get<double>(),
              1.0, 0.002);
}

TEST_F(DividingCli, LevelsAndSeries) {
  const json coarse = measure("--method dividing-cubes --levels 0 --iso 100,120");
  EXPECT_EQ(coarse["settings"]["min_cube_levels"], 0);
  EXPECT_EQ(coarse["settings"]["iso_mode"], "value");
  ASSERT_EQ(coarse["iso_series"].size(), 2u);
  EXPECT_EQ(coarse["iso_series"][1]["iso"], 120.0);
  EXPECT_GT(coarse["iso_series"][0]["objects"][0]["volume_um3"].get<double>(),
            coarse["iso_series"][1]["objects"][0]["volume_um3"].get<double>());
  const auto table =
      run_command(kPinhole + " measure " + stack() + " --method dividing-cubes --levels 1");
  EXPECT_EQ(table.exit_code, 0) << table.err;
  EXPECT_THAT(table.out, HasSubstr("dividing-cubes"));
}

TEST_F(DividingCli, RefusesWhatDoesNotApply) {
  struct Case {
    const char* options;
    const char* message;
  };
  for (const Case c :
       {Case{"--method dividing-cubes --prefilter gaussian-3d",
             "--prefilter gaussian-3d does not apply"},
        Case{"--method dividing-cubes --vertices midpoint", "--vertices does not apply"},
        Case{"--method dividing-cubes --mesh out.ply", "--mesh does not apply"},
        Case{"--method dividing-cubes --threads 2", "--threads does not apply"},
        Case{"--method dividing-cubes --min-cube 0.3", "--min-cube 0.3: expected 1, 1/2"},
        Case{"--method dividing-cubes --levels 9", "--levels 9: expected 0..6"},
        Case{"--method dividing-cubes --levels 2 --min-cube 1/4", "not both"},
        Case{"--levels 2", "--levels applies to --method dividing-cubes only"},
        Case{"--method octree", "--method: octree not in"}}) {
    const auto r = run_command(kPinhole + " measure " + stack() + " " + c.options);
    EXPECT_EQ(r.exit_code, 2) << c.options;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.options;
    EXPECT_EQ(r.out, "") << c.options;
  }
  const auto help = run_command(kPinhole + " measure --help");
  EXPECT_THAT(help.out, HasSubstr("marching-cubes"));
  EXPECT_THAT(help.out, HasSubstr("dividing-cubes"));
}

}  // namespace
