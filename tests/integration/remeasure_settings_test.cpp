// Which settings `pinhole measure` takes from a stack, and what it says of
// them: the command line overrides the stack's record, which overrides the
// defaults; the PSF comes from the record, else the stack's optics, else
// none; a record that cannot be read is refused with one message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "pinhole/acquisition/report/channel_psf.hpp"
#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "run_command.hpp"
#include "scanned_plan.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;

// The quick bead plan, scanned once for the suite.
class QuickScan : public pinhole::test::ScannedPlanTest<QuickScan> {
 public:
  static constexpr const char* kPlan = "bead-quick";
  static constexpr const char* kMeasureKeys = "";

 protected:
  static json measure(const std::string& options) {
    const auto r = run_command(kPinhole + " measure --json " + options + " " + stack());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? json::parse(r.out) : json();
  }
};

TEST_F(QuickScan, AnOptionOverridesTheStacksValueAndTheReportSaysSo) {
  const json m = measure("--min-object-um3 5000");
  const json& s = m["settings"];
  EXPECT_EQ(s["min_object_um3"], 5000.0);
  EXPECT_EQ(s["settings_source"]["min_object_um3"], "command-line");
  EXPECT_EQ(s["settings_source"]["blur_sigma_um"], "stack");
  EXPECT_EQ(s["blur_sigma_um"], report()["settings"]["blur_sigma_um"]);
  EXPECT_TRUE(
      m["objects"].empty());  // the bead (1763 um3) is now below the limit: counted, not listed
  EXPECT_EQ(m["small_objects"]["red"], 1);

  const auto text = run_command(kPinhole + " measure --min-object-um3 5000 " + stack());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  const std::size_t line = text.out.find("settings from the stack: ");
  ASSERT_NE(line, std::string::npos) << text.out;
  const std::string from_stack = text.out.substr(line, text.out.find('\n', line) - line);
  // What the stack changed from the defaults, by name: the PSF; min_object_um3 is the option's.
  EXPECT_EQ(from_stack, "settings from the stack: blur_sigma_um (7 more, as the defaults)");
  EXPECT_THAT(text.out, HasSubstr("as the stack records for the scan (instrument-psf)"));
}

TEST_F(QuickScan, TheBlurCorrectionCanBeSwitchedOffOrReplaced) {
  const json off = measure("--blur-sigma-um none");
  EXPECT_TRUE(off["settings"]["blur_sigma_um"].is_null());
  EXPECT_EQ(off["settings"]["psf"]["source"], "command-line");
  EXPECT_EQ(off["settings"]["settings_source"]["min_object_um3"], "stack");
  ASSERT_EQ(off["objects"].size(), 1u);
  // What is left of the correction is the prefilter's own blur, always corrected.
  EXPECT_LT(off["objects"][0]["volume_correction_um3"].get<double>(),
            report()["objects"][0]["volume_correction_um3"].get<double>());
  EXPECT_NE(off["objects"][0]["volume_um3"], report()["objects"][0]["volume_um3"]);
  const json other = measure("--blur-sigma-um 0.1,0.1,0.3");
  EXPECT_EQ(other["settings"]["blur_sigma_um"], json::parse("[0.1, 0.1, 0.3]"));
  EXPECT_EQ(other["settings"]["settings_source"]["blur_sigma_um"], "command-line");
}

// Without the record, the stack's optics (what pinhole writes: LensNA 1.4,
// Immersion Oil, the channel's wavelengths) give the PSF.
TEST_F(QuickScan, WithoutTheRecordThePsfComesFromTheStacksOptics) {
  const json m = measure("--no-stack-settings");
  const json& s = m["settings"];
  for (const auto& [key, source] : s["settings_source"].items())
    EXPECT_EQ(source, key == "blur_sigma_um" ? "ome-optics" : "default") << key;
  EXPECT_EQ(s["min_object_um3"], 10.0);  // pinhole measure's own default, the example plans' floor
  const json& psf = s["psf"];
  EXPECT_EQ(psf["source"], "ome-optics");
  EXPECT_THAT(psf["model"].get<std::string>(), HasSubstr("confocal, paraxial"));
  EXPECT_EQ(psf["na"], 1.4);
  EXPECT_EQ(psf["excitation_nm"], 561.0);
  EXPECT_EQ(psf["emission_nm"], 615.0);
  pinhole::acquisition::ChannelOptics optics;
  optics.lens_na = 1.4;
  optics.immersion = "Oil";
  optics.excitation_nm = 561;
  optics.emission_nm = 615;
  EXPECT_EQ(s["blur_sigma_um"], json(*pinhole::acquisition::psf_of_channel(optics).sigma_um));
  // Near the instrument's own: the same bead within 0.5 % of the scan's volume.
  ASSERT_EQ(m["objects"].size(), 1u);
  const double live = report()["objects"][0]["volume_um3"];
  EXPECT_NEAR(m["objects"][0]["volume_um3"].get<double>(), live, 0.005 * live);
}

// A bright ball on a dark background, written the way another program would
// (no recorded settings), with or without an objective, or with a record.
std::filesystem::path write_ball(const std::filesystem::path& path,
                                 const pinhole::acquisition::KeyValues& record,
                                 bool with_objective) {
  using namespace pinhole::acquisition;
  StackLayout L;
  L.width = L.height = 32;
  L.size_z = 24;
  L.size_c = 1;
  L.pixel_x_um = L.pixel_y_um = 0.2;
  L.step_z_um = 0.2;
  L.channels = {{"red", "Texas Red", 561.0, 615.0}};
  L.channels[0].measurement = record;
  L.image_name = "ball";
  OmeTiffWriter writer(path, L);
  for (int z = 0; z < L.size_z; ++z) {
    pinhole::drivers::Frame f;
    f.width = f.height = 32;
    f.pixels.resize(f.expected_bytes());
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const double r = std::hypot(x - 15.5, y - 15.5, z - 11.5) * 0.2;
        f.pixels[static_cast<std::size_t>(y * 32 + x)] = r < 1.6 ? 200 : 10;
      }
    f.meta.channel = "red";
    f.meta.grid_index = z;
    f.meta.z_readback_um = z * 0.2;
    if (with_objective)
      f.meta.objective = pinhole::drivers::FrameObjective{"", "", "", 63.0, 1.4, "Oil", ""};
    writer.write(f);
  }
  writer.close();
  return path;
}

TEST(RemeasureSettings, AStackWithoutARecordIsMeasuredWithTheDefaults) {
  pinhole::test::TempDir dir;
  const auto bare = write_ball(dir.path() / "bare.ome.tif", {}, false);
  const auto r = run_command(kPinhole + " measure --json " + bare.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json s = json::parse(r.out)["settings"];
  for (const auto& [key, source] : s["settings_source"].items())
    EXPECT_EQ(source, "default") << key;
  // Neither given nor in the file, and this stack's one ball, cut by the
  // stack's ends, shows no boundary facing z to read the blur from.
  EXPECT_EQ(s["psf"]["source"], "none");
  EXPECT_THAT(s["psf"]["reason"].get<std::string>(),
              HasSubstr("the stack gives no Objective LensNA; not estimable from the data: "));
  EXPECT_TRUE(s["blur_sigma_um"].is_null());
  const auto text = run_command(kPinhole + " measure " + bare.string());
  EXPECT_THAT(text.out, Not(HasSubstr("settings from the stack")));
  EXPECT_THAT(text.out, HasSubstr("no blur correction: the stack gives no Objective LensNA"));

  const auto with_objective = write_ball(dir.path() / "optics.ome.tif", {}, true);
  const auto o = run_command(kPinhole + " measure --json " + with_objective.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(json::parse(o.out)["settings"]["settings_source"]["blur_sigma_um"], "ome-optics");
}

TEST(RemeasureSettings, ARecordThatCannotBeReadIsOneMessageAndExitCode2) {
  pinhole::test::TempDir dir;
  const auto stack =
      write_ball(dir.path() / "bad.ome.tif", {{"iso", "auto"}, {"min_object_um3", "ten"}}, true);
  const auto r = run_command(kPinhole + " measure " + stack.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "pinhole measure: " + stack.string() +
                       ": channel red: the stack's recorded measurement setting "
                       "min_object_um3=\"ten\": expected a "
                       "number >= 0 (--no-stack-settings ignores what it records)\n");
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(run_command(kPinhole + " measure --no-stack-settings " + stack.string()).exit_code, 0);

  const auto twice =
      write_ball(dir.path() / "twice.ome.tif", {{"iso", "auto"}, {"iso", "100"}}, false);
  const auto t = run_command(kPinhole + " measure " + twice.string());
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_THAT(t.err, HasSubstr("measurement setting iso is given twice"));
}

TEST(RemeasureSettings, KeysOfAnotherVersionAreNamedNotApplied) {
  pinhole::test::TempDir dir;
  const auto stack = write_ball(dir.path() / "newer.ome.tif",
                                {{"min_object_um3", "1"}, {"future_knob", "3"}}, false);
  const auto r = run_command(kPinhole + " measure --json " + stack.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json report = json::parse(r.out);
  EXPECT_EQ(report["settings"]["settings_source"]["min_object_um3"], "stack");
  ASSERT_EQ(report["warnings"].size(), 1u);
  EXPECT_THAT(report["warnings"][0].get<std::string>(), HasSubstr("future_knob"));
}

}  // namespace
