// Plans against the instrument they run on: what the devices would refuse at
// the first move, or what would give a black channel, is refused at the place
// in the plan that asks for it; a dim but usable channel is a warning.
#include "pinhole/acquisition/engine/instrument_check.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "pinhole/acquisition/plan/plan_series.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using pinhole::drivers::ConfigError;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

struct Plan {
  std::string stack = "{start_um: 0, step_um: 0.5, slices: 20}";
  std::string top;  // more top-level lines
  std::string channel = "dye: Texas Red, laser_power_pct: 100, gain: 500, pixel_dwell_us: 2";
  std::string text() const {
    return "name: t\n"  // 1
           "hardware: " +
           kConfig +
           "/hardware/sim.yaml\n"  // 2
           "dyes: " +
           kConfig + "/dyes.yaml\n" +  // 3
           "stack: " + stack + "\n" +  // 4
           "channels:\n"               // 5
           "  - {name: red, " +
           channel + "}\n" + top;  // 6
  }
};

const InstrumentTraits& sim_confocal() {
  static const InstrumentTraits traits = traits_of_profile(kConfig + "/hardware/sim.yaml");
  return traits;
}

// The check's error (its place relative to the plan file), or "accepted".
std::string refusal(const Plan& p, std::vector<std::string>* warnings = nullptr) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("plan.yaml", p.text());
  try {
    const std::vector<std::string> w = check_plan_on_instrument(load_plan(file), sim_confocal());
    if (warnings) *warnings = w;
  } catch (const ConfigError& e) {
    return std::string(e.what()).substr(file.string().size());
  }
  return "accepted";
}

TEST(InstrumentCheck, TraitsOfTheSimulatedConfocal) {
  const InstrumentTraits& t = sim_confocal();
  EXPECT_EQ(t.laser_lines_nm, (std::vector<double>{405, 488, 561, 640}));
  ASSERT_TRUE(t.travel);
  EXPECT_EQ(t.travel->min_um, -100);
  EXPECT_EQ(t.travel->max_um, 100);
  ASSERT_TRUE(t.field_px);
  EXPECT_EQ((*t.field_px)[0], 512u);
  EXPECT_TRUE(t.images_simulated_specimen);
  EXPECT_THAT(t.profile_specimen, HasSubstr("specimens/bead.yaml"));
}

TEST(InstrumentCheck, ALaserLineTheLightPathLacksIsRefusedAtTheLine) {
  Plan p;
  p.channel =
      "dye: Texas Red, laser_line_nm: 532, laser_power_pct: 100, gain: 500, pixel_dwell_us: 2";
  const std::string e = refusal(p);
  EXPECT_THAT(e,
              HasSubstr(":6:48: channels[0].laser_line_nm 532 nm is not a laser of sim-confocal"));
  EXPECT_THAT(e, HasSubstr("its lines are 405, 488, 561, 640 nm"));
  EXPECT_THAT(e, HasSubstr("laser_line_nm: 561"));
}

TEST(InstrumentCheck, TheDyesUsualLineIsCheckedAtTheDye) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("plan.yaml", Plan{}.text());
  InstrumentTraits argon = traits_of_profile(kConfig + "/hardware/sim-argon.yaml");
  try {
    check_plan_on_instrument(load_plan(file), argon);
    FAIL() << "accepted Texas Red's 561 nm on an argon laser";
  } catch (const ConfigError& e) {
    EXPECT_THAT(
        e.what(),
        HasSubstr("plan.yaml:6:22: channels[0].dye takes Texas Red's usual line, 561 nm (no "
                  "laser_line_nm given), which is not a laser of sim-confocal-argon"));
    EXPECT_THAT(e.what(), HasSubstr("its lines are 458, 488, 514 nm"));
  }
}

TEST(InstrumentCheck, AZGridOutsideTheTravelIsRefusedAtItsStart) {
  Plan p;
  p.stack = "{start_um: 95, step_um: 0.5, slices: 20}";
  const std::string e = refusal(p);
  EXPECT_THAT(e, HasSubstr(":4:19: stack.start_um puts z at 95..104.5 um, outside the stage's "
                           "travel [-100, 100] um"));
  // The same span from the focus fits: only its extent is known before the scan starts.
  p.stack = "{relative_to: focus, start_um: 95, step_um: 0.5, slices: 20}";
  EXPECT_EQ(refusal(p), "accepted");
  p.stack = "{relative_to: focus, start_um: 0, step_um: 20, slices: 12}";
  EXPECT_THAT(refusal(p),
              HasSubstr("spans 220 um from the focus, more than the stage's whole travel"));
}

TEST(InstrumentCheck, ADyeItsLineBarelyExcitesIsRefused) {
  Plan p;
  p.channel =
      "dye: DAPI, laser_line_nm: 488, emission_nm: [500, 550], laser_power_pct: 100, gain: 500, "
      "pixel_dwell_us: 2";
  const std::string e = refusal(p);
  EXPECT_THAT(e, HasSubstr("channels[0].laser_line_nm 488 nm excites DAPI at less than 0.001 % of "
                           "its peak (358 nm)"));
  EXPECT_THAT(e, HasSubstr("the channel would be noise alone"));
  EXPECT_THAT(e, HasSubstr("its 405 nm line excites DAPI at"));
}

TEST(InstrumentCheck, ADimButUsableChannelIsAWarning) {
  Plan p;  // Texas Red on its blue shoulder: about 4 % of its peak at 488 nm
  p.channel =
      "dye: Texas Red, laser_line_nm: 488, laser_power_pct: 100, gain: 500, pixel_dwell_us: 2";
  std::vector<std::string> warnings;
  EXPECT_EQ(refusal(p, &warnings), "accepted");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(
      warnings[0],
      HasSubstr(
          "plan.yaml:6:48: channels[0].laser_line_nm 488 nm excites Texas Red at only 4.2 %"));
  EXPECT_THAT(warnings[0], HasSubstr("dim channel"));
}

TEST(InstrumentCheck, TheDyesUsualBandMustLieAboveTheLine) {
  Plan p;  // Texas Red's usual band 600-660 nm holds the 640 nm line
  p.channel =
      "dye: Texas Red, laser_line_nm: 640, laser_power_pct: 100, gain: 500, pixel_dwell_us: 2";
  EXPECT_THAT(
      refusal(p),
      HasSubstr(":6:22: channels[0].dye takes Texas Red's usual band, 600-660 nm (no emission_nm "
                "given), which does not lie above the 640 nm laser line"));
}

TEST(InstrumentCheck, ABandThatMissesTheEmissionIsRefused) {
  Plan p;
  p.channel =
      "dye: Texas Red, emission_nm: [800, 850], laser_power_pct: 100, gain: 500, pixel_dwell_us: 2";
  const std::string e = refusal(p);
  EXPECT_THAT(e, HasSubstr("channels[0].emission_nm 800-850 nm passes"));
  EXPECT_THAT(
      e, HasSubstr(
             "of Texas Red's emission (peak 615 nm): the channel would be noise alone; Texas Red's "
             "usual band is 600-660 nm"));
  p.channel =
      "dye: Texas Red, emission_nm: [600, 1300], laser_power_pct: 100, gain: 500, pixel_dwell_us: "
      "2";
  EXPECT_THAT(refusal(p),
              HasSubstr("600-1300 nm is outside what the emission filters of sim-confocal"));
}

TEST(InstrumentCheck, TheDetectorsGainAndFieldAreChecked) {
  Plan p;
  p.channel = "dye: Texas Red, laser_power_pct: 100, gain: 2000, pixel_dwell_us: 2";
  EXPECT_THAT(refusal(p),
              HasSubstr("channels[0].gain 2000 is outside the detector's range on sim-confocal"));
  p = Plan{};
  p.top = "detector: {roi: {x: 400, y: 0, width: 200, height: 100}}\n";
  EXPECT_THAT(
      refusal(p),
      HasSubstr(":7:17: detector.roi 200x100 at (400, 0) does not fit the detector's 512 x 512 "
                "field"));
}

TEST(InstrumentCheck, AChondronPlanOnTheSimulatorNamesItsSpecimen) {
  Plan p;
  p.top = "chondron: {cell: red, capsule: green}\n";
  p.channel =
      "dye: Texas Red, laser_power_pct: 100, gain: 500, pixel_dwell_us: 2, measure: {}}\n"
      "  - {name: green, dye: CMFDA, laser_power_pct: 100, gain: 500, pixel_dwell_us: 2, measure: "
      "{}";
  const std::string e = refusal(p);
  EXPECT_THAT(e, HasSubstr(":8:11: chondron needs a specimen with chondrons"));
  EXPECT_THAT(e, HasSubstr("specimens/bead.yaml"));
  p.top += "simulation: {specimen: " + kConfig + "/specimens/chondron.yaml}\n";
  EXPECT_EQ(refusal(p), "accepted");
  p.top = "simulation: {specimen: " + kConfig + "/specimens/no-such.yaml}\n";
  EXPECT_THAT(refusal(p), HasSubstr(":8:24: simulation.specimen names "));
}

TEST(InstrumentCheck, EveryExamplePlanIsAcceptedByItsInstrument) {
  for (const auto& entry : std::filesystem::directory_iterator(kConfig + "/scans")) {
    SCOPED_TRACE(entry.path().string());
    const PlanSeries series = load_plan_series(entry.path());
    for (const ScanPlan& plan : series.scans) {
      EXPECT_THAT(check_plan_on_instrument(plan, traits_of_profile(plan.hardware_profile)),
                  IsEmpty());
    }
  }
}

}  // namespace
