#pragma once
// The objective and the confocal PSF, approximated as a 3-D Gaussian whose
// widths follow the textbook formulas:
//   lateral FWHM = 0.51 lambda_ex / NA            (pinhole >= 1 AU)
//                = 0.37 lambda_mean / NA          (pinhole well below 1 AU)
//   axial FWHM   = 0.88 lambda_em / (n - sqrt(n^2 - NA^2))   (>= 1 AU)
//                = 0.64 lambda_mean / (n - sqrt(n^2 - NA^2)) (small pinhole)
// with lambda_mean = sqrt(2) lambda_ex lambda_em / sqrt(lambda_ex^2 + lambda_em^2)
// and n the immersion index. Between 0.25 AU and 1 AU the widths are
// interpolated linearly in the pinhole size.
//
// Refractive-index mismatch (an oil objective focusing into an aqueous sample):
// moving the stage by dz moves the focus in the sample by dz * n_sample / n_immersion
// (paraxial), so an object of true axial size T appears T * n_immersion / n_sample
// long in stage coordinates. The PSF, formed in the immersion medium, keeps its
// nominal widths in stage coordinates; in true sample coordinates its axial width
// is nominal * n_sample / n_immersion.

namespace pinhole::sim {

struct Objective {
  double na = 1.4;
  double immersion_index = 1.518;
  double sample_index = 1.518;
  // Stage z at which the focus sits on the coverslip (true and apparent depth agree there).
  double coverslip_z_um = 0.0;
  // Signal attenuation per µm of true depth below the coverslip (spherical aberration,
  // scattering); 0 = none.
  double attenuation_per_um = 0.0;

  // Axial scale: true distance = apparent (stage) distance * axial_scale().
  double axial_scale() const { return sample_index / immersion_index; }
  double true_z_um(double stage_z_um) const {
    return coverslip_z_um + (stage_z_um - coverslip_z_um) * axial_scale();
  }
  double stage_z_um(double true_z_um) const {
    return coverslip_z_um + (true_z_um - coverslip_z_um) / axial_scale();
  }
};

struct PsfWidths {
  double lateral_fwhm_um = 0.0;
  double axial_fwhm_um = 0.0;  // in stage (apparent) coordinates
};

// The formula widths for one excitation line and emission wavelength.
PsfWidths psf_widths(const Objective& objective, double pinhole_au, double excitation_nm,
                     double emission_nm);

// Standard deviations of the Gaussian PSF in true sample coordinates.
struct PsfSigmas {
  double lateral_um = 0.0;
  double axial_um = 0.0;
  bool operator==(const PsfSigmas&) const = default;
};
PsfSigmas psf_sigmas_true(const Objective& objective, const PsfWidths& widths);

constexpr double kFwhmPerSigma = 2.3548200450309493;  // 2 sqrt(2 ln 2)

}  // namespace pinhole::sim
