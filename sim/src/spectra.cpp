#include "pinhole/sim/spectra.hpp"

#include <algorithm>
#include <cmath>

#include "pinhole/sim/optics.hpp"

namespace pinhole::sim {

namespace {
const double kJoin = std::exp(-0.5);  // Gaussian value one sigma from the peak

// Integral of exp(-(x - p)^2 / 2 s^2) over [a, b].
double gaussian_integral(double p, double s, double a, double b) {
  if (!(a < b)) return 0.0;
  const double k = s * std::sqrt(2.0);
  return s * std::sqrt(M_PI / 2.0) * (std::erf((b - p) / k) - std::erf((a - p) / k));
}
}  // namespace

double excitation_efficiency(const drivers::SpectralBand& band, double wavelength_nm) {
  const double s = band.fwhm_nm / kFwhmPerSigma;
  const double d = wavelength_nm - band.peak_nm;
  if (d >= -s) return std::exp(-0.5 * d * d / (s * s));
  return kJoin * std::exp((d + s) / (kExcitationTailSigmas * s));
}

double emission_fraction(const drivers::SpectralBand& band, double min_nm, double max_nm) {
  const double s = band.fwhm_nm / kFwhmPerSigma, p = band.peak_nm;
  const double tail = kEmissionTailSigmas * s;
  const double join = p + s;
  auto integral = [&](double a, double b) {  // unnormalised emission over [a, b]
    double sum = gaussian_integral(p, s, a, std::min(b, join));
    const double lo = std::max(a, join);
    if (lo < b) sum += kJoin * tail * (std::exp(-(lo - join) / tail) - std::exp(-(b - join) / tail));
    return sum;
  };
  const double total = integral(-1e9, 1e9);
  return std::clamp(integral(min_nm, max_nm) / total, 0.0, 1.0);
}

}  // namespace pinhole::sim
