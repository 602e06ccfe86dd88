#include "pinhole/acquisition/report/channel_psf.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "pinhole/acquisition/report/psf_from_optics.hpp"

namespace pinhole::acquisition {
namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::optional<PsfModel> model_for(const std::string& acquisition_mode) {
  if (acquisition_mode.empty() || acquisition_mode == "LaserScanningConfocalMicroscopy" ||
      acquisition_mode == "SpinningDiskConfocal")
    return PsfModel::ConfocalParaxial;
  if (acquisition_mode == "WideField") return PsfModel::WidefieldNonparaxial;
  return std::nullopt;
}

std::string model_name(PsfModel model) {
  switch (model) {
    case PsfModel::WidefieldParaxial:
      return "widefield, paraxial (Zhang, Zerubia & Olivo-Marin 2007)";
    case PsfModel::WidefieldNonparaxial:
      return "widefield, nonparaxial (Zhang, Zerubia & Olivo-Marin 2007)";
    case PsfModel::ConfocalParaxial:
      return "confocal, paraxial (Zhang, Zerubia & Olivo-Marin 2007)";
    case PsfModel::ConfocalNonparaxial:
      return "confocal, nonparaxial (Zhang, Zerubia & Olivo-Marin 2007)";
  }
  return "";
}

std::string with_unreadable(std::string missing, const ChannelOptics& optics) {
  for (const std::string& u : optics.unreadable) missing += "; " + u;
  return missing;
}

}  // namespace

std::optional<double> immersion_index(const std::string& immersion) {
  const std::string name = lower(immersion);
  if (name == "oil") return 1.518;  // ISO 8036 immersion oil at 546 nm
  if (name == "water" || name == "waterdipping") return 1.333;
  if (name == "glycerol") return 1.47;
  if (name == "air") return 1.0;
  return std::nullopt;
}

ChannelPsf psf_of_channel(const ChannelOptics& optics) {
  ChannelPsf out;
  const auto model = model_for(optics.acquisition_mode);
  if (!model) {
    out.missing = fmt::format("no PSF model for AcquisitionMode {}", optics.acquisition_mode);
    return out;
  }
  if (!optics.lens_na) {
    out.missing = with_unreadable("the stack gives no Objective LensNA", optics);
    return out;
  }
  if (!optics.emission_nm) {
    out.missing = with_unreadable("the stack gives no Channel EmissionWavelength", optics);
    return out;
  }
  nlohmann::json assumed = nlohmann::json::array();
  MicroscopeOptics o;
  o.na = *optics.lens_na;
  o.emission_nm = *optics.emission_nm;
  if (optics.refractive_index) {
    o.refractive_index = *optics.refractive_index;
  } else if (const auto n = immersion_index(optics.immersion)) {
    o.refractive_index = *n;
    assumed.push_back(fmt::format("refractive index {} of Immersion {}", *n, optics.immersion));
  } else {
    out.missing =
        with_unreadable(optics.immersion.empty()
                            ? "the stack gives neither ObjectiveSettings RefractiveIndex nor the "
                              "objective's Immersion"
                            : fmt::format("the stack gives no ObjectiveSettings RefractiveIndex, "
                                          "and Immersion {} has no known index",
                                          optics.immersion),
                        optics);
    return out;
  }
  const bool confocal =
      *model == PsfModel::ConfocalParaxial || *model == PsfModel::ConfocalNonparaxial;
  if (confocal) {
    if (optics.excitation_nm) {
      o.excitation_nm = *optics.excitation_nm;
    } else {
      o.excitation_nm = o.emission_nm;
      assumed.push_back("excitation wavelength = emission wavelength (no ExcitationWavelength)");
    }
    const double airy_um = airy_unit_um(o.na, o.emission_nm);
    if (optics.pinhole_diameter_um && optics.magnification) {
      o.pinhole_radius_um = *optics.pinhole_diameter_um / (2.0 * *optics.magnification);
      assumed.push_back(
          fmt::format("PinholeSize back-projected through the objective's magnification {} alone",
                      *optics.magnification));
    } else {
      o.pinhole_radius_um = 0.5 * airy_um;
      assumed.push_back(optics.pinhole_diameter_um
                            ? "pinhole 1 Airy unit (PinholeSize without a magnification)"
                            : "pinhole 1 Airy unit (no PinholeSize)");
    }
    out.inputs["excitation_nm"] = o.excitation_nm;
    out.inputs["pinhole_radius_um"] = o.pinhole_radius_um;
    out.inputs["pinhole_au"] = 2.0 * o.pinhole_radius_um / airy_um;
  }
  try {
    const GaussianPsf psf = gaussian_psf(o, *model);
    out.sigma_um = std::array<double, 3>{psf.lateral_um, psf.lateral_um, psf.axial_um};
  } catch (const std::invalid_argument& e) {
    out.missing = e.what();
    out.inputs = nlohmann::json::object();
    return out;
  }
  out.inputs["model"] = model_name(*model);
  out.inputs["na"] = o.na;
  out.inputs["refractive_index"] = o.refractive_index;
  out.inputs["emission_nm"] = o.emission_nm;
  out.inputs["assumed"] = assumed;
  return out;
}

}  // namespace pinhole::acquisition
