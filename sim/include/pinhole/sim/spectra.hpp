#pragma once
// Dye spectra as the simulator uses them. The dye library gives each band's
// peak and FWHM; a pure Gaussian would make bleed-through vanish (exp(-20) a
// hundred nm from the peak), which real dyes do not do. So each band keeps its
// Gaussian core and gains the tail real spectra have:
//  * excitation: beyond one sigma on the blue side, an exponential shoulder
//    (higher singlet states) with decay length 2 sigma; the red side stays Gaussian;
//  * emission: beyond one sigma on the red side, an exponential (vibronic) tail
//    with decay length 1.5 sigma; the blue side stays Gaussian.
// Both are continuous at the joins; the peak value is 1.

#include "pinhole/drivers/dye.hpp"

namespace pinhole::sim {

constexpr double kExcitationTailSigmas = 2.0;
constexpr double kEmissionTailSigmas = 1.5;

// Relative excitation at `wavelength_nm` (1 at the peak).
double excitation_efficiency(const drivers::SpectralBand& excitation, double wavelength_nm);
// Fraction of all emitted photons inside [min_nm, max_nm].
double emission_fraction(const drivers::SpectralBand& emission, double min_nm, double max_nm);

}  // namespace pinhole::sim
