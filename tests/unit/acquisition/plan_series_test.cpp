// Plan files with a list of scans: entries inherit the shared keys, override
// them key by key and channel by name, and every error in the shared part or
// in any entry names file:line:column and the entry's key path.
#include "pinhole/acquisition/plan/plan_series.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "temp_file.hpp"

using namespace pinhole::acquisition;
using pinhole::drivers::ConfigError;
using ::testing::HasSubstr;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

// Shared keys on lines 1-18, `scans:` on line 19, its entries from line 20.
std::string series_text(const std::string& scans, const std::string& shared_channel_extra = "") {
  return "name: series\n"                                // 1
         "hardware: " + kConfig + "/hardware/sim.yaml\n"  // 2
         "dyes: " + kConfig + "/dyes.yaml\n"             // 3
         "stack:\n"                                      // 4
         "  start_um: 0\n"                               // 5
         "  step_um: 0.5\n"                              // 6
         "  slices: 10\n"                                // 7
         "channels:\n"                                   // 8
         "  - name: green\n"                             // 9
         "    dye: CMFDA\n"                              // 10
         "    laser_power_pct: 20\n"                     // 11
         "    gain: 600\n"                               // 12
         "    pixel_dwell_us: 2\n"                       // 13
         "  - name: red\n"                               // 14
         "    dye: Texas Red\n"                          // 15
         "    laser_power_pct: 40\n"                     // 16
         "    gain: 700\n" +                             // 17
         "    pixel_dwell_us: 2\n" +                     // 18
         shared_channel_extra + "scans:\n" + scans;
}

PlanSeries load(const std::string& text) {
  pinhole::test::TempDir dir;
  return load_plan_series(dir.write("series.yaml", text));
}

std::string error_of(const std::string& text) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("series.yaml", text);
  try {
    load_plan_series(file);
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    return message.substr(file.string().size());
  }
  return "no error";
}

TEST(PlanSeries, ShippedGainSeriesIsFourScansOfOneBeadAtRisingGain) {
  const PlanSeries series = load_plan_series(kConfig + "/scans/bead-gain-series.yaml");
  ASSERT_TRUE(series.is_list);
  EXPECT_EQ(series.name, "bead-gain-series");
  ASSERT_EQ(series.scans.size(), 4u);
  const std::vector<double> gains{400, 450, 500, 550};
  for (std::size_t i = 0; i < 4; ++i) {
    const ScanPlan& p = series.scans[i];
    EXPECT_EQ(p.name, "bead-gain-" + std::to_string(static_cast<int>(gains[i])));
    ASSERT_EQ(p.channels.size(), 1u);
    EXPECT_EQ(p.channels[0].detector.gain, gains[i]);
    // Everything else is the shared part.
    EXPECT_EQ(p.grid.slices, 38);
    EXPECT_DOUBLE_EQ(p.grid.step_um, 0.5);
    EXPECT_EQ(p.channels[0].detector.roi.width, 128u);
    EXPECT_DOUBLE_EQ(p.channels[0].detector.pixel_dwell_us, 4.0);
    EXPECT_TRUE(p.channels[0].measure);
    EXPECT_TRUE(p.channels[0].blur_from_instrument_psf);
    EXPECT_EQ(p.source, kConfig + "/scans/bead-gain-series.yaml");
  }
}

TEST(PlanSeries, ASinglePlanIsASeriesOfOne) {
  const PlanSeries series = load_plan_series(kConfig + "/scans/bead-quick.yaml");
  EXPECT_FALSE(series.is_list);
  ASSERT_EQ(series.scans.size(), 1u);
  EXPECT_EQ(series.scans[0].name, "bead-quick");
}

TEST(PlanSeries, EntriesOverrideKeyByKeyAndChannelByNameKeepingTheSharedOrder) {
  const PlanSeries series = load(series_text(
      "  - name: a\n"
      "  - name: b\n"
      "    stack: {slices: 20, passes: 2}\n"
      "    channels: [{name: red, gain: 650, measure: {iso: 40}}]\n"
      "  - name: c\n"
      "    stack: {stop_um: 2}\n"                       // replaces the shared slices
      "    channels: [{name: green, exposure_us: 100}]\n"));  // replaces the shared dwell
  ASSERT_EQ(series.scans.size(), 3u);
  const ScanPlan& a = series.scans[0];
  const ScanPlan& b = series.scans[1];
  const ScanPlan& c = series.scans[2];
  EXPECT_EQ(a.grid.slices, 10);
  EXPECT_EQ(a.passes.count, 1);
  EXPECT_EQ(b.grid.slices, 20);
  EXPECT_EQ(b.passes.count, 2);
  EXPECT_DOUBLE_EQ(b.grid.step_um, 0.5);
  ASSERT_EQ(b.channels.size(), 2u);
  EXPECT_EQ(b.channels[0].name, "green");
  EXPECT_EQ(b.channels[1].name, "red");
  EXPECT_EQ(b.channels[0].detector.gain, 600);
  EXPECT_EQ(b.channels[1].detector.gain, 650);
  EXPECT_DOUBLE_EQ(b.channels[1].light.laser_power_pct, 40);
  ASSERT_TRUE(b.channels[1].measure);
  EXPECT_EQ(b.channels[1].measure_settings.iso, 40.0);
  EXPECT_FALSE(a.channels[1].measure) << "an entry's override must not leak into the others";
  EXPECT_EQ(a.channels[1].detector.gain, 700);
  EXPECT_EQ(c.grid.slices, 5);
  EXPECT_DOUBLE_EQ(c.channels[0].detector.exposure_us, 100);
  EXPECT_DOUBLE_EQ(c.channels[0].detector.pixel_dwell_us, 0);
  EXPECT_DOUBLE_EQ(c.channels[1].detector.pixel_dwell_us, 2);
}

TEST(PlanSeries, AnErrorInAnEntryNamesItsPositionAndPath) {
  // The position is where the entry wrote the value; the path counts channels as the
  // merged plan has them (red is the shared list's second).
  EXPECT_EQ(error_of(series_text("  - name: a\n"
                                 "  - name: b\n"
                                 "    channels: [{name: red, gain: -5}]\n")),
            ":22:34: scans[1].channels[1].gain must be between 0 and 10000 (got -5)");
  EXPECT_EQ(error_of(series_text("  - name: a\n"
                                 "    stak: {slices: 3}\n")),
            ":21:5: scans[0].stak is not a known key (expected one of: name, description, hardware, dyes, "
            "simulation, stack, detector, channels, channel_order, chondron, time)");
  EXPECT_EQ(error_of(series_text("  - name: a\n"
                                 "    stack: {slices: lots}\n")),
            ":21:21: scans[0].stack.slices must be an integer (got 'lots')");
}

TEST(PlanSeries, AnErrorInTheSharedPartPointsAtItWithTheEntryThatUsesIt) {
  std::string text = series_text("  - name: a\n");
  text.replace(text.find("gain: 700"), 9, "gain: loud");
  EXPECT_EQ(error_of(text), ":17:11: scans[0].channels[1].gain must be a number (got 'loud')");
  EXPECT_EQ(error_of(series_text("  - name: a\n") + "stack2: {}\n"),
            ":21:1: stack2 is not a known key (expected one of: name, description, hardware, dyes, simulation, "
            "stack, detector, channels, channel_order, chondron, time, scans)");
}

TEST(PlanSeries, ListMistakesAreRefusedWithPositions) {
  EXPECT_EQ(error_of(series_text("  - name: a\n  - name: a\n")),
            ":21:11: scans[1].name repeats scan name 'a' (each scan needs its own output files)");
  EXPECT_EQ(error_of(series_text("  []\n")), ":20:3: scans must list at least one scan");
  EXPECT_EQ(error_of(series_text("  - bead\n")),
            ":20:5: scans[0] must be a mapping (a scan: name and the keys it changes)");
  EXPECT_EQ(error_of(series_text("  - stack: {slices: 4}\n")),
            ":20:5: scans[0] needs a name (each scan writes NAME.ome.tif and NAME.report.json)");
  EXPECT_THAT(error_of(series_text("  - name: a\n    channels: [{name: blue, gain: 5}]\n")),
              HasSubstr(":21:23: scans[0].channels[0].name names no shared channel (shared: green, red)"));
  EXPECT_THAT(error_of(series_text("  - name: a\n    channels: [{name: red, gain: 5}, {name: red, gain: 6}]\n")),
              HasSubstr(":21:45: scans[0].channels[1].name repeats channel name 'red'"));
  EXPECT_THAT(error_of(series_text("  - name: ../x\n")), HasSubstr(":20:11: scans[0].name must be a plain file-name-safe name"));
}

TEST(PlanSeries, MeasureSettingsMergeAndAPrefilterChoiceDropsTheSharedSigma) {
  const PlanSeries series = load(series_text(
      "  - name: a\n"
      "  - name: b\n"
      "    channels: [{name: red, measure: {prefilter: none}}]\n",
      "    measure: {iso: 30, prefilter: gaussian-3d, gaussian_sigma_um: [0.1, 0.1, 0.2]}\n"));
  const auto& a = series.scans[0].channels[1].measure_settings;
  const auto& b = series.scans[1].channels[1].measure_settings;
  EXPECT_EQ(a.prefilter, pinhole::processing::Prefilter::Gaussian3D);
  EXPECT_EQ(b.prefilter, pinhole::processing::Prefilter::None);
  EXPECT_EQ(b.iso, 30.0) << "the shared iso is kept";
}

}  // namespace
