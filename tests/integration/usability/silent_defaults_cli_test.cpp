// Defaults that change results are not silent: the implicit dye library is
// named where it was looked for, a chondron plan on the simulator names its
// specimen, `pinhole measure` lists objects from 10 um3 like the example plans
// and says how many smaller ones it left out, and outputs already there are
// not written over without --force.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "quick_plan.hpp"

using nlohmann::json;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

TEST(SilentDefaultsCli, APlanWithoutDyesNamesTheLibraryItLookedFor) {
  TempDir dir;
  QuickPlan p;
  std::string text = p.text();
  const std::string dyes = "dyes: " + kSource + "/config/dyes.yaml\n";
  text.erase(text.find(dyes), dyes.size());
  const fs::path plan = dir.write("plans/mine.yaml", text);
  const auto r = pinhole("validate " + quote(plan));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.err, HasSubstr(plan.string() + ":1:1: "));
  EXPECT_THAT(r.err, HasSubstr("no dyes: given"));
  EXPECT_THAT(r.err, HasSubstr("../dyes.yaml"));
  EXPECT_THAT(r.err, HasSubstr((dir.path() / "dyes.yaml").string()));
  EXPECT_THAT(r.err, HasSubstr("give dyes: PATH"));
}

TEST(SilentDefaultsCli, AChondronPlanWithoutASpecimenIsRefusedOnTheSimulator) {
  TempDir dir;
  QuickPlan p;
  p.top = "chondron: {cell: green, capsule: red}\n";
  p.channel =
      "{name: green, dye: CMFDA, laser_power_pct: 100, gain: 500, pixel_dwell_us: 4, measure: {}}";
  p.more_channels =
      "  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, pixel_dwell_us: 4, "
      "measure: {}}\n";
  for (const char* command : {"validate ", "scan --dry-run "}) {
    const auto r = pinhole(command + quote(p.write(dir)));
    EXPECT_EQ(r.exit_code, 2) << command;
    EXPECT_THAT(r.err, HasSubstr(":4:11: chondron needs a specimen with chondrons")) << command;
    EXPECT_THAT(r.err, HasSubstr("specimens/bead.yaml")) << command;
  }
}

class DarkStack : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    QuickPlan p;  // the laser off: nothing but noise specks, which the plan lists from 0 um3
    p.channel =
        "{name: red, dye: Texas Red, laser_power_pct: 0, gain: 500, offset: 8, pixel_dwell_us: "
        "4.0,\n"
        "     measure: {iso: auto, min_object_um3: 0}}";
    scanned_ = std::make_unique<ScannedQuickPlan>(p);
  }
  static void TearDownTestSuite() { scanned_.reset(); }
  void SetUp() override { ASSERT_EQ(scanned_->scan.exit_code, 0) << scanned_->scan.err; }
  static fs::path stack() { return scanned_->stack(); }
  static inline std::unique_ptr<ScannedQuickPlan> scanned_;
};

TEST_F(DarkStack, MeasureListsFrom10Um3LikeThePlansAndSaysWhatItLeftOut) {
  const json scanned = json::parse(read_text(scanned_->report()));
  ASSERT_GE(scanned["objects"].size(), 20u);
  // Without the record (a plain TIFF has none), the default applies.
  const auto j = pinhole("measure --json --no-stack-settings " + quote(stack()));
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const json m = json::parse(j.out);
  EXPECT_EQ(m["settings"]["min_object_um3"], 10.0);
  EXPECT_EQ(m["settings"]["settings_source"]["min_object_um3"], "default");
  EXPECT_TRUE(m["objects"].empty());
  const int small = m["small_objects"]["red"];
  EXPECT_GE(small, 20);

  const auto text = pinhole("measure --no-stack-settings " + quote(stack()));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("red: " + std::to_string(small) +
                                  " objects under min_object_um3 10 um3 not listed "
                                  "(--min-object-um3 0 lists them)"));
}

TEST(SilentDefaultsCli, OutputsThereAlreadyAreNotWrittenOverWithoutForce) {
  TempDir dir;
  const fs::path plan = QuickPlan{}.write(dir);
  const std::string scan = "scan -q " + quote(plan) + " --out " + quote(dir.path() / "out");
  ASSERT_EQ(pinhole(scan).exit_code, 0);
  const auto before = fs::last_write_time(dir.path() / "out" / "quick.ome.tif");
  const auto again = pinhole(scan);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.err, HasSubstr((dir.path() / "out" / "quick.ome.tif").string() + " exists"));
  EXPECT_THAT(again.err, HasSubstr("--force"));
  EXPECT_EQ(fs::last_write_time(dir.path() / "out" / "quick.ome.tif"), before);
  EXPECT_EQ(pinhole(scan + " --force").exit_code, 0);

  const fs::path stack = dir.path() / "out" / "quick.ome.tif";
  const fs::path mesh = dir.write("bead.ply", "not a mesh yet");
  const auto m = pinhole("measure " + quote(stack) + " --mesh " + quote(mesh));
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_THAT(m.err, HasSubstr(mesh.string() + " exists"));
  EXPECT_EQ(read_text(mesh), "not a mesh yet");
  EXPECT_EQ(pinhole("measure " + quote(stack) + " --mesh " + quote(mesh) + " --force").exit_code,
            0);

  const fs::path simulated = dir.path() / "out" / "sim.ome.tif";
  const std::string simulate = "simulate " + kSource + "/config/specimens/bead.yaml --plan " +
                               quote(plan) + " --out " + quote(simulated);
  ASSERT_EQ(pinhole(simulate).exit_code, 0);
  const auto s = pinhole(simulate);
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_THAT(s.err, HasSubstr(simulated.string() + " exists"));
  EXPECT_EQ(pinhole(simulate + " --force").exit_code, 0);
}

}  // namespace
}  // namespace pinhole::test
