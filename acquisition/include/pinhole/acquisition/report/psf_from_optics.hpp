#pragma once
// The point-spread function of a fluorescence microscope as a separable 3-D
// Gaussian, from its optics: the least-squares Gaussian approximations of the
// diffraction-limited PSF of Zhang, Zerubia & Olivo-Marin, "Gaussian
// approximations of fluorescence microscope point-spread function models",
// Applied Optics 46(10), 1819-1829 (2007). With k = 2 pi / lambda:
//
//   widefield, paraxial:
//     sigma_r = sqrt(2) / (k_em NA),  sigma_z = 2 sqrt(6) n / (k_em NA^2)
//   widefield, nonparaxial (alpha = asin(NA / n), c = cos alpha, t = c^(3/2)):
//     sigma_r = 1 / (n k) * [(4 - 7 t + 3 c^(7/2)) / (7 (1 - t))]^(-1/2)
//     sigma_z = 5 sqrt(7) (1 - t)
//               / (sqrt(6) n k [4 c^5 - 25 c^(7/2) + 42 c^(5/2) - 25 t + 4]^(1/2))
//   confocal, paraxial (r = the pinhole radius in the sample, c1 = k_ex r NA,
//   c2 = k_em r NA, J0 and J1 of c2, D = J0^2 + J1^2 - 1):
//     sigma_r = sqrt(2) / sqrt(c1^2 / r^2 + (4 c2 J0 J1 - 8 J1^2) / (r^2 D))
//     sigma_z = 2 sqrt(6) / sqrt(c1^2 NA^2 / (r^2 n^2)
//                                - (48 c2^2 (J0^2 + J1^2) - 192 J1^2) / (n^2 k_em^2 r^4 D))
//   confocal, nonparaxial (s, z: the lateral and axial widefield sigmas at
//   lambda_ex and lambda_em; e = 2 s_em^4 (exp(r^2 / (2 s_em^2)) - 1)):
//     sigma_r = sqrt(s_ex^2 e / (e + r^2 s_ex^2)),  sigma_z = z_ex z_em / sqrt(z_ex^2 + z_em^2)
//
// The paraxial forms assume small aperture angles and overestimate the axial
// width at a high NA; the nonparaxial confocal form's axial width is that of
// a point pinhole whatever the pinhole's size (channel_psf.hpp says which is
// used). sigma_z is along the optical axis in a medium of index n: in stage
// coordinates when the sample matches the immersion medium.

namespace pinhole::acquisition {

struct MicroscopeOptics {
  double na = 0.0;                // numerical aperture, 0 < NA < n
  double refractive_index = 0.0;  // of the immersion medium
  double excitation_nm = 0.0;
  double emission_nm = 0.0;
  double pinhole_radius_um = 0.0;  // confocal only: back-projected into the sample, >= 0
};

enum class PsfModel {
  WidefieldParaxial,
  WidefieldNonparaxial,
  ConfocalParaxial,
  ConfocalNonparaxial,
};

struct GaussianPsf {
  double lateral_um = 0.0;  // sigma in x and in y
  double axial_um = 0.0;    // sigma in z
};

// std::invalid_argument when an input is out of range (NA >= n, a wavelength <= 0, ...).
// ConfocalParaxial needs a pinhole radius > 0 (its terms cancel as it
// closes: 1e-4 relative off at 0.001 AU); the others take 0 too.
GaussianPsf gaussian_psf(const MicroscopeOptics& optics, PsfModel model);

// The diameter of 1 Airy unit in the sample, 1.22 lambda / NA, in um.
double airy_unit_um(double na, double wavelength_nm);

}  // namespace pinhole::acquisition
