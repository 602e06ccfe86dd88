#include "pinhole/drivers/dye.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "temp_file.hpp"

using pinhole::drivers::ConfigError;
using pinhole::drivers::ConfigNode;
using pinhole::drivers::DyeLibrary;
using ::testing::HasSubstr;

namespace {

TEST(DyeLibrary, ShippedLibraryHasTheDyesPlansUse) {
  const auto library = DyeLibrary::load(std::string(PINHOLE_SOURCE_DIR) + "/config/dyes.yaml");
  for (const char* name : {"CMFDA", "Texas Red", "DAPI", "FITC", "Alexa 488", "Alexa 568", "Cy5"}) {
    const auto* dye = library.find(name);
    ASSERT_NE(dye, nullptr) << name;
    EXPECT_GT(dye->emission.peak_nm, dye->excitation.peak_nm) << name;
    EXPECT_GT(dye->laser_line_nm, 0) << name;
  }
  EXPECT_EQ(library.find("CellTracker Green"), library.find("CMFDA"));
  EXPECT_EQ(library.find("Alexa Fluor 488"), library.find("Alexa 488"));
  EXPECT_EQ(library.find("GFP"), nullptr);
  EXPECT_DOUBLE_EQ(library.find("CMFDA")->excitation.peak_nm, 492);
  EXPECT_DOUBLE_EQ(library.find("Texas Red")->emission.peak_nm, 615);
}

TEST(SpectralBand, IsAGaussianOfTheGivenWidth) {
  const pinhole::drivers::SpectralBand band{520, 40};
  EXPECT_DOUBLE_EQ(band.at(520), 1.0);
  EXPECT_NEAR(band.at(540), 0.5, 1e-12);  // half maximum at half the FWHM
  EXPECT_NEAR(band.fraction_in(0, 520), 0.5, 1e-12);
  EXPECT_NEAR(band.fraction_in(0, 2000), 1.0, 1e-12);
  EXPECT_NEAR(band.fraction_in(500, 540), 0.7610, 1e-3);  // +-1.177 sigma
}

std::string error_of(const std::string& yaml) {
  try {
    DyeLibrary::from_config(ConfigNode::parse(yaml, "dyes.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DyeLibrary, BadEntriesAreRefusedWithTheirPosition) {
  EXPECT_EQ(error_of("dyes:\n  X:\n    excitation: {peak_nm: 500, fwhm_nm: 30}\n"),
            "dyes.yaml:3:5: dyes.X.emission is required");
  EXPECT_EQ(error_of("dyes:\n  X:\n    excitation: {peak_nm: 500, fwhm_nm: 30}\n"
                     "    emission: {peak_nm: 480, fwhm_nm: 30}\n"),
            "dyes.yaml:4:25: dyes.X.emission.peak_nm must be longer than the excitation peak "
            "(500 nm): emission is Stokes-shifted");
  EXPECT_THAT(error_of("dyes:\n  X:\n    excitation: {peak_nm: 500, fwhm_nm: 30}\n"
                       "    emission: {peak_nm: 520, fwhm_nm: 30}\n    colour: green\n"),
              HasSubstr("dyes.yaml:5:5: dyes.X.colour is not a known key"));
  EXPECT_THAT(error_of("dyes:\n  X:\n    excitation: {peak_nm: 5000, fwhm_nm: 30}\n"),
              HasSubstr("dyes.X.excitation.peak_nm must be between 200 and 1500 (got 5000)"));
  EXPECT_THAT(error_of("dyes: []\n"), HasSubstr("dyes must map dye names to their spectra"));
}

}  // namespace
