// `pinhole measure --blur-sigma-um estimate` and `pinhole psf` on a stack of
// known blur (the measurer tests' phantom, written as a plain TIFF): the
// estimate in the terminal and in the report, and the refusal of a stack
// without boundaries.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tiffio.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "run_command.hpp"
#include "support/phantom.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kPinhole = PINHOLE_BIN;
const std::string kVoxel = " --voxel-um 0.1946,0.1946,0.2622";

void write_stack(const std::filesystem::path& path, int w, int h,
                 const std::vector<std::vector<std::uint8_t>>& planes) {
  TIFF* tif = TIFFOpen(path.c_str(), "w");
  if (!tif) throw std::runtime_error("cannot create " + path.string());
  for (const auto& plane : planes) {
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, w);
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, h);
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 8);
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, h);
    TIFFWriteEncodedStrip(tif, 0, const_cast<std::uint8_t*>(plane.data()), tmsize_t(plane.size()));
    TIFFWriteDirectory(tif);
  }
  TIFFClose(tif);
}

class PsfCli : public ::testing::Test {
 protected:
  void SetUp() override {
    namespace t = pinhole::processing::testing;
    t::PhantomSpec spec;
    spec.width = spec.height = 60;
    spec.depth = 46;
    spec.psf_sigma_xy_um = 0.106;
    spec.psf_sigma_z_um = 0.297;
    t::Ellipsoid e;
    e.center_um = {5.83, 5.79, 5.9};
    e.semi_axes_um = {3.2, 3.0, 3.1};
    const t::Phantom ph = t::render(spec, {e});
    truth_ = ph.blur_sigma_um;
    stack_ = dir_.path() / "bead.tif";
    write_stack(stack_, spec.width, spec.height, ph.slices8);
  }
  pinhole::test::TempDir dir_;
  std::filesystem::path stack_;
  std::array<double, 3> truth_{};
};

TEST_F(PsfCli, MeasureWithTheEstimatedBlur) {
  const auto r = run_command(kPinhole + " measure --json --blur-sigma-um estimate" + kVoxel + " " +
                             stack_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json report = json::parse(r.out);
  const json& settings = report["settings"];
  EXPECT_EQ(settings["psf"]["source"], "estimated");
  ASSERT_TRUE(settings["blur_sigma_um"].is_array());
  EXPECT_NEAR(settings["blur_sigma_um"][0].get<double>() / truth_[0], 1, 0.05);
  EXPECT_NEAR(settings["blur_sigma_um"][2].get<double>() / truth_[2], 1, 0.05);
  EXPECT_EQ(settings["psf"]["estimable"], true);
  EXPECT_GT(settings["psf"]["sigma_z_se_um"].get<double>(), 0);
  EXPECT_EQ(settings["blur_sigma_um"][2], settings["psf"]["sigma_z_um"]);
  ASSERT_EQ(report["objects"].size(), 1u);
  // The same numbers as with the blur given by hand.
  const auto given = run_command(kPinhole + " measure --json --blur-sigma-um " +
                                 std::to_string(settings["blur_sigma_um"][0].get<double>()) + "," +
                                 std::to_string(settings["blur_sigma_um"][1].get<double>()) + "," +
                                 std::to_string(settings["blur_sigma_um"][2].get<double>()) +
                                 kVoxel + " " + stack_.string());
  ASSERT_EQ(given.exit_code, 0) << given.err;
  EXPECT_NEAR(json::parse(given.out)["objects"][0]["volume_um3"].get<double>(),
              report["objects"][0]["volume_um3"].get<double>(), 1e-3);
}

// Neither on the command line nor in the file (a plain TIFF): read from the data.
TEST_F(PsfCli, WithoutAPsfTheEstimateIsTheDefault) {
  const auto r = run_command(kPinhole + " measure --json" + kVoxel + " " + stack_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json settings = json::parse(r.out)["settings"];
  EXPECT_EQ(settings["settings_source"]["blur_sigma_um"], "estimated");
  EXPECT_EQ(settings["psf"]["source"], "estimated");
  ASSERT_TRUE(settings["blur_sigma_um"].is_array());
  EXPECT_NEAR(settings["blur_sigma_um"][2].get<double>() / truth_[2], 1, 0.05);
  const auto text = run_command(kPinhole + " measure" + kVoxel + " " + stack_.string());
  EXPECT_THAT(text.out, HasSubstr("um estimated from the data: sigma_xy"));
}

TEST_F(PsfCli, TerminalSaysWhereTheBlurCameFrom) {
  const auto r =
      run_command(kPinhole + " measure --blur-sigma-um estimate" + kVoxel + " " + stack_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("estimated from the data: sigma_xy 0.1"));
  EXPECT_THAT(r.out, HasSubstr(" +- "));
  EXPECT_THAT(r.out, HasSubstr("sigma_z 0.3"));
}

TEST_F(PsfCli, PsfCommand) {
  const auto text = run_command(kPinhole + " psf" + kVoxel + " " + stack_.string());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("blur estimated from the data: sigma_xy"));
  EXPECT_THAT(text.out, HasSubstr("--blur-sigma-um "));
  const auto r = run_command(kPinhole + " psf --json" + kVoxel + " " + stack_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["schema"], "pinhole.psf-estimate/1");
  EXPECT_NEAR(j["sigma_xy_um"].get<double>() / truth_[0], 1, 0.05);
  EXPECT_NEAR(j["sigma_z_um"].get<double>() / truth_[2], 1, 0.05);
  EXPECT_GT(j["lateral_profiles"].get<int>(), 100);
}

TEST_F(PsfCli, StackWithoutBoundariesIsRefused) {
  write_stack(stack_, 20, 20,
              std::vector<std::vector<std::uint8_t>>(8, std::vector<std::uint8_t>(400, 40)));
  for (const std::string command : {" measure --blur-sigma-um estimate", " psf"}) {
    const auto r = run_command(kPinhole + command + kVoxel + " " + stack_.string());
    EXPECT_EQ(r.exit_code, 2) << command;
    EXPECT_THAT(r.err, HasSubstr("the PSF cannot be estimated from the data: no boundaries"))
        << command;
    EXPECT_THAT(r.err, HasSubstr("--blur-sigma-um X,Y,Z")) << command;
  }
  // Dividing cubes has no blur correction, estimated or not.
  const auto d =
      run_command(kPinhole + " measure --method dividing-cubes --blur-sigma-um estimate" + kVoxel +
                  " " + stack_.string());
  EXPECT_EQ(d.exit_code, 2);
}

}  // namespace
