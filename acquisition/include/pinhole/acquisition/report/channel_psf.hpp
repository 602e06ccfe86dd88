#pragma once
// The PSF a channel's own metadata imply (ChannelOptics: what an OME-TIFF
// says of its objective, wavelengths and pinhole), as the Gaussian sigmas of
// blur-bias correction, by psf_from_optics.hpp. Confocal channels (the
// default when the file does not say AcquisitionMode) take the paraxial
// confocal form, the one whose axial width follows the pinhole (the
// nonparaxial one gives the point-pinhole width at any pinhole); WideField
// channels the nonparaxial widefield form. What the file does not say is
// assumed and listed: the immersion medium's index from its name, the
// excitation wavelength from the emission's, a pinhole of 1 Airy unit.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "pinhole/acquisition/storage/channel_metadata.hpp"

namespace pinhole::acquisition {

struct ChannelPsf {
  std::optional<std::array<double, 3>> sigma_um;  // x, y, z; empty when the metadata do not suffice
  // {"model", "na", "refractive_index", "excitation_nm", "emission_nm",
  //  "pinhole_radius_um", "pinhole_au", "assumed": [...]} when sigma_um is set.
  nlohmann::json inputs = nlohmann::json::object();
  std::string missing;  // why sigma_um is empty: what the file lacks
};

ChannelPsf psf_of_channel(const ChannelOptics& optics);

// The index of an OME immersion medium (Oil, Water, WaterDipping, Glycerol, Air; any case).
std::optional<double> immersion_index(const std::string& immersion);

}  // namespace pinhole::acquisition
