// The PSF a channel's OME optics imply: which model, what is assumed when
// the file is silent, what is missing; and how it agrees with the
// simulator's own PSF for every example hardware profile and dye.
#include "pinhole/acquisition/report/channel_psf.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "pinhole/acquisition/report/psf_from_optics.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "pinhole/sim/optics.hpp"
#include "pinhole/sim/sim_world.hpp"

namespace pinhole::acquisition {
namespace {

using ::testing::HasSubstr;

// What pinhole writes for the simulator's profile (config/hardware/sim.yaml).
ChannelOptics sim_stack_channel() {
  ChannelOptics o;
  o.lens_na = 1.4;
  o.magnification = 63;
  o.immersion = "Oil";
  o.excitation_nm = 561;
  o.emission_nm = 615;
  return o;
}

TEST(ChannelPsf, AConfocalStackWithoutPinholeOrIndexAssumesOilAndOneAiryUnit) {
  const ChannelPsf psf = psf_of_channel(sim_stack_channel());
  ASSERT_TRUE(psf.sigma_um) << psf.missing;
  const double radius = 0.5 * airy_unit_um(1.4, 615);
  const GaussianPsf expected =
      gaussian_psf({1.4, 1.518, 561, 615, radius}, PsfModel::ConfocalParaxial);
  EXPECT_EQ(*psf.sigma_um,
            (std::array<double, 3>{expected.lateral_um, expected.lateral_um, expected.axial_um}));
  EXPECT_THAT(psf.inputs["model"].get<std::string>(), HasSubstr("confocal, paraxial"));
  EXPECT_EQ(psf.inputs["refractive_index"], 1.518);
  EXPECT_DOUBLE_EQ(psf.inputs["pinhole_au"].get<double>(), 1.0);
  EXPECT_EQ(psf.inputs["assumed"].size(), 2u) << psf.inputs.dump();
  EXPECT_THAT(psf.inputs["assumed"].dump(), HasSubstr("Immersion Oil"));
  EXPECT_THAT(psf.inputs["assumed"].dump(), HasSubstr("no PinholeSize"));
}

TEST(ChannelPsf, WhatTheFileStatesIsUsedAsItIs) {
  ChannelOptics o = sim_stack_channel();
  o.refractive_index = 1.515;
  o.immersion = "Multi";  // the index given wins; the medium's name is not needed
  o.pinhole_diameter_um = 50.0;
  o.magnification = 100.0;
  o.acquisition_mode = "SpinningDiskConfocal";
  const ChannelPsf psf = psf_of_channel(o);
  ASSERT_TRUE(psf.sigma_um) << psf.missing;
  const GaussianPsf expected =
      gaussian_psf({1.4, 1.515, 561, 615, 0.25}, PsfModel::ConfocalParaxial);
  EXPECT_EQ((*psf.sigma_um)[2], expected.axial_um);
  EXPECT_EQ(psf.inputs["pinhole_radius_um"], 0.25);
  EXPECT_DOUBLE_EQ(psf.inputs["pinhole_au"].get<double>(), 0.5 / airy_unit_um(1.4, 615));
  ASSERT_EQ(psf.inputs["assumed"].size(), 1u);
  EXPECT_THAT(psf.inputs["assumed"][0].get<std::string>(), HasSubstr("magnification 100 alone"));
}

TEST(ChannelPsf, AWidefieldChannelNeedsNoExcitationOrPinhole) {
  ChannelOptics o = sim_stack_channel();
  o.acquisition_mode = "WideField";
  o.excitation_nm.reset();
  const ChannelPsf psf = psf_of_channel(o);
  ASSERT_TRUE(psf.sigma_um) << psf.missing;
  const GaussianPsf expected =
      gaussian_psf({1.4, 1.518, 0, 615, 0}, PsfModel::WidefieldNonparaxial);
  EXPECT_EQ((*psf.sigma_um)[0], expected.lateral_um);
  EXPECT_FALSE(psf.inputs.contains("pinhole_au"));
}

TEST(ChannelPsf, AConfocalChannelWithoutExcitationTakesTheEmissionWavelength) {
  ChannelOptics o = sim_stack_channel();
  o.excitation_nm.reset();
  const ChannelPsf psf = psf_of_channel(o);
  ASSERT_TRUE(psf.sigma_um);
  EXPECT_EQ(psf.inputs["excitation_nm"], 615.0);
  EXPECT_THAT(psf.inputs["assumed"].dump(),
              HasSubstr("excitation wavelength = emission wavelength"));
}

TEST(ChannelPsf, WhatIsMissingIsSaid) {
  ChannelOptics no_na = sim_stack_channel();
  no_na.lens_na.reset();
  no_na.unreadable = {"Objective LensNA=\"1,4\" is not a positive number"};
  EXPECT_EQ(
      psf_of_channel(no_na).missing,
      "the stack gives no Objective LensNA; Objective LensNA=\"1,4\" is not a positive number");
  ChannelOptics no_emission = sim_stack_channel();
  no_emission.emission_nm.reset();
  EXPECT_THAT(psf_of_channel(no_emission).missing, HasSubstr("no Channel EmissionWavelength"));
  ChannelOptics unknown_medium = sim_stack_channel();
  unknown_medium.immersion = "Multi";
  EXPECT_THAT(psf_of_channel(unknown_medium).missing,
              HasSubstr("Immersion Multi has no known index"));
  unknown_medium.immersion = "";
  EXPECT_THAT(psf_of_channel(unknown_medium).missing,
              HasSubstr("neither ObjectiveSettings RefractiveIndex nor"));
  ChannelOptics two_photon = sim_stack_channel();
  two_photon.acquisition_mode = "MultiPhotonMicroscopy";
  EXPECT_EQ(psf_of_channel(two_photon).missing,
            "no PSF model for AcquisitionMode MultiPhotonMicroscopy");
  ChannelOptics impossible = sim_stack_channel();
  impossible.lens_na = 1.6;  // above oil's index
  const ChannelPsf refused = psf_of_channel(impossible);
  EXPECT_FALSE(refused.sigma_um);
  EXPECT_THAT(refused.missing, HasSubstr("NA must be > 0 and below the refractive index"));
  for (const ChannelPsf& p : {psf_of_channel(no_na), psf_of_channel(two_photon), refused})
    EXPECT_FALSE(p.sigma_um);
}

TEST(ChannelPsf, ImmersionMediaByName) {
  EXPECT_EQ(immersion_index("oil"), 1.518);
  EXPECT_EQ(immersion_index("Water"), 1.333);
  EXPECT_EQ(immersion_index("WaterDipping"), 1.333);
  EXPECT_EQ(immersion_index("Glycerol"), 1.47);
  EXPECT_EQ(immersion_index("Air"), 1.0);
  EXPECT_EQ(immersion_index("Multi"), std::nullopt);
}

// The simulator images with the textbook FWHM formulas (sim/optics.hpp); the
// stack's optics, as pinhole writes them for each example profile, give the
// Zhang et al. confocal approximation. Measured: lateral +3.9 % for every dye,
// axial +8.4 % (DAPI) to +14.9 % (Cy5), at the profiles' 1.4 NA oil, 1 AU.
TEST(ChannelPsf, AgreesWithTheSimulatorsPsfForTheExampleProfiles) {
  int compared = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(PINHOLE_SOURCE_DIR) + "/config/hardware")) {
    const drivers::ConfigNode profile = drivers::ConfigNode::load_file(entry.path());
    if (!profile.optional_child("simulation")) continue;
    const auto world = sim::SimWorld::from_profile(profile);
    const sim::Optics& optics = world->params().optics;
    ChannelOptics written;
    if (const auto objective = profile.optional_child("objective")) {
      written.lens_na = objective->number("na");
      written.immersion = objective->string("immersion");
    } else {  // no Objective in the stack: what a writer stating the index gives
      written.lens_na = optics.objective.na;
      written.refractive_index = optics.objective.immersion_index;
    }
    EXPECT_EQ(*written.lens_na, optics.objective.na) << entry.path();
    for (const auto& [name, dye] : world->dyes().dyes()) {
      if (dye.laser_line_nm <= 0) continue;
      written.excitation_nm = dye.laser_line_nm;
      written.emission_nm = dye.emission.peak_nm;
      const ChannelPsf psf = psf_of_channel(written);
      ASSERT_TRUE(psf.sigma_um) << psf.missing;
      const sim::PsfWidths widths = sim::psf_widths(optics.objective, optics.pinhole_au,
                                                    dye.laser_line_nm, dye.emission.peak_nm);
      const double lateral = widths.lateral_fwhm_um / sim::kFwhmPerSigma;
      const double axial = widths.axial_fwhm_um / sim::kFwhmPerSigma;
      EXPECT_NEAR((*psf.sigma_um)[0] / lateral, 1.04, 0.01) << entry.path() << " " << name;
      EXPECT_NEAR((*psf.sigma_um)[2] / axial, 1.115, 0.04) << entry.path() << " " << name;
      ++compared;
    }
  }
  EXPECT_GE(compared, 4 * 7);  // four profiles with a simulation, seven dyes with a laser line
}

}  // namespace
}  // namespace pinhole::acquisition
