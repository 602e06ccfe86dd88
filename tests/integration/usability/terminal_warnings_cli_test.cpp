// What the report warns of reaches the terminal: marked lines after the results
// table of `pinhole scan` and `pinhole measure` (with --json, only in the JSON);
// a chondron plan's cell, total and pericellular volumes and its pairing
// failures are printed, not only written; a channel without signal says so.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "quick_plan.hpp"

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

// The plateau clips; the PSF is known, but the quick plan's 1 um z steps
// leave no rim along z to read the contrast from (the note goes on to say so).
const std::string kSaturated =
    "red: auto iso: more than half of the plateau is saturated: the iso-level reads low (the rims "
    "below the clip could not be read";

// Where `needle` starts in `text`, npos-safe for EXPECT_LT.
std::size_t at(const std::string& text, const std::string& needle) {
  const std::size_t p = text.find(needle);
  return p == std::string::npos ? text.size() + 1 : p;
}

class SaturatedScan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    QuickPlan p;  // at 550 V the bead's plateau clips at 255 in 8 bits
    p.channel =
        "{name: red, dye: Texas Red, laser_power_pct: 100, gain: 550, offset: 8, pixel_dwell_us: "
        "4.0,\n"
        "     measure: {iso: auto, min_object_um3: 10, blur_correction: psf}}";
    scanned_ = std::make_unique<ScannedQuickPlan>(p);
  }
  static void TearDownTestSuite() { scanned_.reset(); }
  void SetUp() override { ASSERT_EQ(scanned_->scan.exit_code, 0) << scanned_->scan.err; }
  static fs::path stack() { return scanned_->stack(); }
  static inline std::unique_ptr<ScannedQuickPlan> scanned_;
};

TEST_F(SaturatedScan, TheScanWarnsAfterItsTable) {
  const json report = json::parse(read_text(scanned_->report()));
  ASSERT_THAT(report["warnings"].dump(), HasSubstr("saturated"));
  EXPECT_THAT(scanned_->scan.out, HasSubstr("warning: " + kSaturated));
  EXPECT_LT(at(scanned_->scan.out, "red      1 "), at(scanned_->scan.out, "warning: "));
}

TEST_F(SaturatedScan, MeasureWarnsAfterItsTableAndJsonKeepsItInTheReport) {
  const auto text = pinhole("measure " + quote(stack()));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("warning: " + kSaturated));
  EXPECT_LT(at(text.out, "red      1 "), at(text.out, "warning: "));

  const auto j = pinhole("measure --json " + quote(stack()));
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const json report = json::parse(j.out);  // nothing but the report on stdout
  EXPECT_THAT(report["warnings"].dump(), HasSubstr("saturated"));
  EXPECT_THAT(j.err, Not(HasSubstr("warning: ")));
}

QuickPlan chondron_plan(const std::string& capsule_measure) {
  QuickPlan p;
  p.top = "simulation: {specimen: " + kSource +
          "/config/specimens/chondron.yaml}\n"
          "chondron: {cell: green, capsule: red}\n";
  p.channel =
      "{name: green, dye: CMFDA, laser_line_nm: 488, laser_power_pct: 100, emission_nm: [500, "
      "550], "
      "gain: 500, offset: 8, pixel_dwell_us: 4.0, measure: {iso: auto, min_object_um3: 10}}";
  p.more_channels =
      "  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8, pixel_dwell_us: "
      "4.0, "
      "measure: " +
      capsule_measure + "}\n";
  return p;
}

TEST(TerminalWarningsCli, ChondronVolumesArePrintedBesideTheirTruth) {
  TempDir dir;
  const auto r =
      pinhole("scan -q " + quote(chondron_plan("{iso: auto, min_object_um3: 10}").write(dir)) +
              " --out " + quote(dir.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json chondron = json::parse(read_text(dir.path() / "quick.report.json"))["chondron"];
  ASSERT_EQ(chondron["chondrons"].size(), 1u) << chondron.dump(2);
  const json& c = chondron["chondrons"][0];
  EXPECT_THAT(r.out, HasSubstr("cell_um3"));
  EXPECT_THAT(r.out, HasSubstr("total_um3"));
  EXPECT_THAT(r.out, HasSubstr("pericell_um3"));
  for (const char* key : {"cell_volume_um3", "total_volume_um3", "pericellular_volume_um3"}) {
    char number[32];
    std::snprintf(number, sizeof number, "%.2f", c[key].get<double>());
    EXPECT_THAT(r.out, HasSubstr(number)) << key;
  }
  char error[32];
  std::snprintf(error, sizeof error, "%+.3f%%", c["error_pct"]["pericellular"].get<double>());
  EXPECT_THAT(r.out, HasSubstr(error));
  EXPECT_THAT(r.out, HasSubstr("chondron-1"));
}

TEST(TerminalWarningsCli, AChondronPairingFailureIsPrinted) {
  TempDir dir;  // no capsule object is listed, so the cell has none around it
  const auto r =
      pinhole("scan -q " + quote(chondron_plan("{iso: auto, min_object_um3: 1e9}").write(dir)) +
              " --out " + quote(dir.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out,
              HasSubstr("unpaired green object 1: no capsule object of channel red encloses it"));
}

TEST(TerminalWarningsCli, AChannelWithoutSignalIsCalledNoise) {
  TempDir dir;
  QuickPlan p;  // the laser off: the channel holds the detector's noise alone
  p.channel =
      "{name: red, dye: Texas Red, laser_power_pct: 0, gain: 500, offset: 8, pixel_dwell_us: 4.0,\n"
      "     measure: {iso: auto, min_object_um3: 0}}";
  const auto r = pinhole("scan -q " + quote(p.write(dir)) + " --out " + quote(dir.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json report = json::parse(read_text(dir.path() / "quick.report.json"));
  ASSERT_GE(report["objects"].size(), 20u);
  EXPECT_THAT(r.out,
              HasSubstr("warning: red: " + std::to_string(report["objects"].size()) + " objects"));
  EXPECT_THAT(r.out, HasSubstr("what a channel without signal measures"));
  EXPECT_THAT(report["warnings"].dump(), HasSubstr("without signal"));
}

}  // namespace
}  // namespace pinhole::test
