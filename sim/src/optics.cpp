#include "pinhole/sim/optics.hpp"

#include <algorithm>
#include <cmath>

namespace pinhole::sim {

PsfWidths psf_widths(const Objective& objective, double pinhole_au, double excitation_nm,
                     double emission_nm) {
  const double na = objective.na;
  const double n = objective.immersion_index;
  const double mean_nm = std::sqrt(2.0) * excitation_nm * emission_nm /
                         std::sqrt(excitation_nm * excitation_nm + emission_nm * emission_nm);
  const double axial_denominator = n - std::sqrt(n * n - na * na);
  const double wide_lateral = 0.51 * excitation_nm / na;
  const double narrow_lateral = 0.37 * mean_nm / na;
  const double wide_axial = 0.88 * emission_nm / axial_denominator;
  const double narrow_axial = 0.64 * mean_nm / axial_denominator;
  // 0 at <= 0.25 AU (the "well below 1 AU" regime), 1 at >= 1 AU.
  const double w = std::clamp((pinhole_au - 0.25) / 0.75, 0.0, 1.0);
  PsfWidths widths;
  widths.lateral_fwhm_um = 1e-3 * (narrow_lateral + w * (wide_lateral - narrow_lateral));
  widths.axial_fwhm_um = 1e-3 * (narrow_axial + w * (wide_axial - narrow_axial));
  return widths;
}

PsfSigmas psf_sigmas_true(const Objective& objective, const PsfWidths& widths) {
  return {widths.lateral_fwhm_um / kFwhmPerSigma,
          widths.axial_fwhm_um / kFwhmPerSigma * objective.axial_scale()};
}

}  // namespace pinhole::sim
