#include "pinhole/acquisition/report/psf_from_optics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace pinhole::acquisition {
namespace {

void require(bool ok, const char* what, double value) {
  if (!ok) throw std::invalid_argument(fmt::format("PSF from optics: {} (got {})", what, value));
}

GaussianPsf widefield_paraxial(double k, double na, double n) {
  return {std::sqrt(2.0) / (k * na), 2.0 * std::sqrt(6.0) * n / (k * na * na)};
}

// The nonparaxial widefield sigmas at the vacuum wavenumber k = 2 pi / lambda.
// Below NA / n = 0.05 its terms cancel in double precision, and the paraxial
// form it tends to is within 0.1 % there.
GaussianPsf widefield_nonparaxial(double k, double na, double n) {
  if (na / n < 0.05) return widefield_paraxial(k, na, n);
  const double nk = n * k;
  const double c = std::cos(std::asin(na / n));
  const double t = std::pow(c, 1.5);
  const double lateral =
      1.0 / (nk * std::sqrt((4.0 - 7.0 * t + 3.0 * std::pow(c, 3.5)) / (7.0 * (1.0 - t))));
  const double axial_terms =
      4.0 * std::pow(c, 5.0) - 25.0 * std::pow(c, 3.5) + 42.0 * std::pow(c, 2.5) - 25.0 * t + 4.0;
  const double axial = 5.0 * std::sqrt(7.0) * (1.0 - t) / (nk * std::sqrt(6.0 * axial_terms));
  return {lateral, axial};
}

}  // namespace

double airy_unit_um(double na, double wavelength_nm) {
  require(std::isfinite(na) && na > 0.0, "NA must be > 0", na);
  require(std::isfinite(wavelength_nm) && wavelength_nm > 0.0, "the wavelength must be > 0 nm",
          wavelength_nm);
  return 1.22 * wavelength_nm * 1e-3 / na;
}

GaussianPsf gaussian_psf(const MicroscopeOptics& o, PsfModel model) {
  const double n = o.refractive_index;
  require(std::isfinite(n) && n >= 1.0, "the refractive index must be >= 1", n);
  require(std::isfinite(o.na) && o.na > 0.0 && o.na < n,
          "NA must be > 0 and below the refractive index", o.na);
  require(std::isfinite(o.emission_nm) && o.emission_nm > 0.0,
          "the emission wavelength must be > 0 nm", o.emission_nm);
  const bool confocal =
      model == PsfModel::ConfocalParaxial || model == PsfModel::ConfocalNonparaxial;
  if (confocal) {
    require(std::isfinite(o.excitation_nm) && o.excitation_nm > 0.0,
            "the excitation wavelength must be > 0 nm", o.excitation_nm);
    require(std::isfinite(o.pinhole_radius_um) && o.pinhole_radius_um >= 0.0,
            "the pinhole radius must be >= 0 um", o.pinhole_radius_um);
  }
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double na = o.na;
  const double k_em = kTwoPi / (o.emission_nm * 1e-3);  // per um
  const double k_ex = confocal ? kTwoPi / (o.excitation_nm * 1e-3) : 0.0;
  const double r = o.pinhole_radius_um;

  switch (model) {
    case PsfModel::WidefieldParaxial:
      return widefield_paraxial(k_em, na, n);
    case PsfModel::WidefieldNonparaxial:
      return widefield_nonparaxial(k_em, na, n);
    case PsfModel::ConfocalParaxial: {
      require(r > 0.0, "the paraxial confocal model needs a pinhole radius > 0 um", r);
      const double c1 = k_ex * r * na;
      const double c2 = k_em * r * na;
      const double j0 = std::cyl_bessel_j(0.0, c2);
      const double j1 = std::cyl_bessel_j(1.0, c2);
      const double ring = j0 * j0 + j1 * j1 - 1.0;  // < 0 for every c2 > 0
      const double lateral =
          std::sqrt(2.0) /
          std::sqrt(c1 * c1 / (r * r) + (4.0 * c2 * j0 * j1 - 8.0 * j1 * j1) / (r * r * ring));
      const double axial = 2.0 * std::sqrt(6.0) /
                           std::sqrt(c1 * c1 * na * na / (r * r * n * n) -
                                     (48.0 * c2 * c2 * (j0 * j0 + j1 * j1) - 192.0 * j1 * j1) /
                                         (n * n * k_em * k_em * r * r * r * r * ring));
      return {lateral, axial};
    }
    case PsfModel::ConfocalNonparaxial: {
      const GaussianPsf ex = widefield_nonparaxial(k_ex, na, n);
      const GaussianPsf em = widefield_nonparaxial(k_em, na, n);
      const double axial = ex.axial_um * em.axial_um / std::hypot(ex.axial_um, em.axial_um);
      if (r == 0.0)
        return {ex.lateral_um * em.lateral_um / std::hypot(ex.lateral_um, em.lateral_um), axial};
      const double s_em2 = em.lateral_um * em.lateral_um;
      const double s_ex2 = ex.lateral_um * ex.lateral_um;
      // expm1: a small pinhole's exp(x) - 1 without the cancellation.
      const double e = 2.0 * s_em2 * s_em2 * std::expm1(r * r / (2.0 * s_em2));
      if (!std::isfinite(e)) return {ex.lateral_um, axial};  // a pinhole many Airy units wide
      return {std::sqrt(s_ex2 * e / (e + r * r * s_ex2)), axial};
    }
  }
  return {};
}

}  // namespace pinhole::acquisition
