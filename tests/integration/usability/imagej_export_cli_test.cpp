// `pinhole export --imagej`: a stack Debian's ImageJ (no Bio-Formats) opens as
// a hyperstack with the right x, y and z calibration and its channels apart,
// checked by an ImageJ macro run headless; the pixels are the stack's own.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "quick_plan.hpp"

using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

const std::string kImageJJar = "/usr/share/java/ij.jar";
const std::string kHere = kSource + "/tests/integration/usability";

bool have_imagej() {
  return fs::exists(kImageJJar) &&
         run_command("command -v java && command -v javac").exit_code == 0;
}

// The macro imagej_hyperstack.ijm on `file` as ImageJ's own reader opens it (RunImageJMacro.java).
std::string imagej_sees(const fs::path& classes, const fs::path& file) {
  const auto r =
      run_command("java -Djava.awt.headless=true -cp " + kImageJJar + ":" + quote(classes) +
                  " RunImageJMacro " + kHere + "/imagej_hyperstack.ijm " + quote(file));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out;
}

class ImageJExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    QuickPlan p;  // two channels, two passes, mono16: what ImageJ must keep apart and in z order
    p.stack = "{start_um: 0.0, step_um: 0.8, slices: 24, passes: 2, settle: {time_ms: 2}}";
    p.top = "simulation: {specimen: " + kSource + "/config/specimens/bead-layered.yaml}\n";
    p.channel =
        "{name: green, dye: CMFDA, laser_line_nm: 488, laser_power_pct: 100, emission_nm: [500, "
        "550], "
        "gain: 450, offset: 8, pixel_dwell_us: 4.0}";
    p.more_channels =
        "  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 450, offset: 8, "
        "pixel_dwell_us: 4.0}\n";
    std::string text = p.text();
    text.replace(text.find("format: mono8"), 13, "format: mono16");
    scan_ = new CommandResult(pinhole("scan -q " + quote(dir_->write("layered.yaml", text)) +
                                      " --out " + quote(dir_->path())));
    if (have_imagej()) {
      javac_ =
          new CommandResult(run_command("javac -cp " + kImageJJar + " -d " + quote(dir_->path()) +
                                        " " + kHere + "/RunImageJMacro.java"));
    }
  }
  static void TearDownTestSuite() {
    delete javac_;
    delete scan_;
    delete dir_;
  }
  void SetUp() override {
    if (!javac_) {
      GTEST_SKIP() << "ImageJ (" << kImageJJar
                   << ") or a JDK missing (tools/install-deps.sh installs imagej and "
                   << "openjdk-17-jdk-headless)";
    }
    ASSERT_EQ(javac_->exit_code, 0) << javac_->err;
    ASSERT_EQ(scan_->exit_code, 0) << scan_->err;
  }
  static fs::path stack() { return dir_->path() / "quick.ome.tif"; }
  static inline TempDir* dir_ = nullptr;
  static inline CommandResult* scan_ = nullptr;
  static inline CommandResult* javac_ = nullptr;
};

TEST_F(ImageJExport, ImageJOpensTheExportAsACalibratedHyperstackOfTwoChannels) {
  const fs::path out = dir_->path() / "quick.imagej.tif";
  const auto r = pinhole("export --imagej " + quote(stack()) + " " + quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr(out.string()));
  const std::string seen = imagej_sees(dir_->path(), out);
  EXPECT_THAT(seen, HasSubstr("dims 128 128 2 24 1\n"));
  EXPECT_THAT(seen, HasSubstr("voxel 0.194600 0.194600 0.800000 \u00B5m\n"));
  EXPECT_THAT(seen, HasSubstr("hyperstack 1 composite 1 bits 16\n"));

  // Every plane where ImageJ puts it: channel c, slice z holds the stack's plane (c, z).
  acquisition::StackReader reader(stack());
  std::ostringstream expected;
  expected << "pixels";
  for (int z = 0; z < 24; ++z)
    for (int c = 0; c < 2; ++c) expected << ' ' << reader.read_plane(c, z).value(64, 64);
  EXPECT_THAT(seen, HasSubstr(expected.str() + "\n"));
}

TEST_F(ImageJExport, TheExportReadsBackWithItsCalibrationAndTheStacksNumbers) {
  const fs::path out = dir_->path() / "again.tif";
  ASSERT_EQ(pinhole("export --imagej " + quote(stack()) + " " + quote(out)).exit_code, 0);
  const auto again = pinhole("export --imagej " + quote(stack()) + " " + quote(out));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.err, HasSubstr("--force"));
  acquisition::StackReader reader(out);
  EXPECT_EQ(reader.info().kind, acquisition::StackKind::ImageJ);
  EXPECT_EQ(reader.info().size_c, 2);
  EXPECT_EQ(reader.info().size_z, 24);
  ASSERT_TRUE(reader.info().voxel_um.complete());
  EXPECT_NEAR(*reader.info().voxel_um.z, 0.8, 1e-9);
  EXPECT_NEAR(*reader.info().voxel_um.x, 0.1946, 1e-6);  // XResolution is a float
}

TEST(ImageJExportCli, TheOmeStackInPlainImageJIsSaidPlainly) {
  const auto help = pinhole("export --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("Bio-Formats"));
  const auto none = pinhole("export /nonexistent.ome.tif /tmp/x.tif");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.err, HasSubstr("--imagej"));
}

}  // namespace
}  // namespace pinhole::test
