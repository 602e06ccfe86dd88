// The Gaussian PSF approximations (Zhang, Zerubia & Olivo-Marin 2007) against
// what they must tend to, over objectives from dry 0.3 to oil 1.4 and
// wavelengths from 405 to 700 nm: the confocal forms to the product of the
// excitation and emission widefield PSFs as the pinhole closes and to the
// excitation's as it opens, the nonparaxial widefield form to the paraxial one
// as the aperture angle shrinks; widths that scale with the wavelength.
#include "pinhole/acquisition/report/psf_from_optics.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace pinhole::acquisition {
namespace {

struct Lens {
  double na, n;
};
const Lens kLenses[] = {{0.3, 1.0},   {0.75, 1.0}, {0.95, 1.0},
                        {1.2, 1.333}, {1.3, 1.47}, {1.4, 1.518}};
const std::pair<double, double> kWavelengths[] = {{405, 461}, {488, 517}, {561, 615}, {640, 700}};

std::vector<MicroscopeOptics> cases(double pinhole_au) {
  std::vector<MicroscopeOptics> out;
  for (const Lens& lens : kLenses)
    for (const auto& [ex, em] : kWavelengths)
      out.push_back({lens.na, lens.n, ex, em, 0.5 * pinhole_au * airy_unit_um(lens.na, em)});
  return out;
}

// The paraxial widefield sigmas at one wavelength: sqrt(2) / (k NA), 2 sqrt(6) n / (k NA^2).
GaussianPsf paraxial_widefield(double na, double n, double nm) {
  const double k = 2.0 * std::numbers::pi / (nm * 1e-3);
  return {std::sqrt(2.0) / (k * na), 2.0 * std::sqrt(6.0) * n / (k * na * na)};
}

double product_width(double a, double b) {
  return a * b / std::hypot(a, b);
}  // of two Gaussians multiplied

TEST(PsfFromOptics, WidefieldParaxialIsTheClosedForm) {
  for (const MicroscopeOptics& o : cases(1.0)) {
    const GaussianPsf psf = gaussian_psf(o, PsfModel::WidefieldParaxial);
    EXPECT_NEAR(psf.lateral_um / (0.2250791 * o.emission_nm * 1e-3 / o.na), 1.0, 1e-6);
    EXPECT_NEAR(
        psf.axial_um / (0.7796968 * o.refractive_index * o.emission_nm * 1e-3 / (o.na * o.na)), 1.0,
        1e-6);
  }
}

TEST(PsfFromOptics, NonparaxialWidefieldTendsToParaxialAtSmallApertures) {
  for (double na : {0.06, 0.1, 0.15, 0.2}) {
    for (const auto& [ex, em] : kWavelengths) {
      const MicroscopeOptics o{na, 1.0, ex, em, 0.0};
      const GaussianPsf wide = gaussian_psf(o, PsfModel::WidefieldNonparaxial);
      const GaussianPsf paraxial = gaussian_psf(o, PsfModel::WidefieldParaxial);
      const double s2 = na * na;  // sin^2 of the aperture angle: the order of the difference
      EXPECT_NEAR(wide.lateral_um / paraxial.lateral_um, 1.0, s2) << na;
      EXPECT_NEAR(wide.axial_um / paraxial.axial_um, 1.0, 3.0 * s2) << na;
      EXPECT_LT(wide.axial_um, paraxial.axial_um)
          << na;  // the paraxial form overestimates the depth
    }
  }
}

TEST(PsfFromOptics, ConfocalTendsToTheExcitationTimesEmissionPsfAsThePinholeCloses) {
  for (const MicroscopeOptics& o : cases(0.01)) {
    const GaussianPsf ex = paraxial_widefield(o.na, o.refractive_index, o.excitation_nm);
    const GaussianPsf em = paraxial_widefield(o.na, o.refractive_index, o.emission_nm);
    const GaussianPsf psf = gaussian_psf(o, PsfModel::ConfocalParaxial);
    EXPECT_NEAR(psf.lateral_um / product_width(ex.lateral_um, em.lateral_um), 1.0, 1e-3) << o.na;
    EXPECT_NEAR(psf.axial_um / product_width(ex.axial_um, em.axial_um), 1.0, 1e-3) << o.na;

    MicroscopeOptics closed = o;
    closed.pinhole_radius_um = 0.0;
    const GaussianPsf nex =
        gaussian_psf({o.na, o.refractive_index, o.excitation_nm, o.excitation_nm, 0.0},
                     PsfModel::WidefieldNonparaxial);
    const GaussianPsf nem = gaussian_psf(o, PsfModel::WidefieldNonparaxial);
    const GaussianPsf point = gaussian_psf(closed, PsfModel::ConfocalNonparaxial);
    EXPECT_NEAR(point.lateral_um / product_width(nex.lateral_um, nem.lateral_um), 1.0, 1e-12);
    EXPECT_NEAR(point.axial_um / product_width(nex.axial_um, nem.axial_um), 1.0, 1e-12);
    EXPECT_NEAR(gaussian_psf(o, PsfModel::ConfocalNonparaxial).lateral_um / point.lateral_um, 1.0,
                1e-4);
  }
}

TEST(PsfFromOptics, ConfocalTendsToTheExcitationPsfAsThePinholeOpens) {
  for (const MicroscopeOptics& o : cases(50.0)) {
    const GaussianPsf ex = paraxial_widefield(o.na, o.refractive_index, o.excitation_nm);
    const GaussianPsf psf = gaussian_psf(o, PsfModel::ConfocalParaxial);
    EXPECT_NEAR(psf.lateral_um / ex.lateral_um, 1.0, 1e-3) << o.na;
    EXPECT_NEAR(psf.axial_um / ex.axial_um, 1.0, 1e-3) << o.na;
    const GaussianPsf nex =
        gaussian_psf({o.na, o.refractive_index, o.excitation_nm, o.excitation_nm, 0.0},
                     PsfModel::WidefieldNonparaxial);
    EXPECT_NEAR(gaussian_psf(o, PsfModel::ConfocalNonparaxial).lateral_um / nex.lateral_um, 1.0,
                1e-6)
        << o.na;
  }
}

// The axial width grows with the pinhole up to the open limit; the lateral
// one grows up to 1 AU and then overshoots the open limit slightly (the fit
// takes in the first ring), by at most 2 %.
TEST(PsfFromOptics, ConfocalWidthsGrowWithThePinholeBetweenTheLimits) {
  for (const MicroscopeOptics& base : cases(1.0)) {
    const GaussianPsf open = paraxial_widefield(base.na, base.refractive_index, base.excitation_nm);
    double last_lateral = 0.0, last_axial = 0.0, last_nonparaxial = 0.0;
    for (double au : {0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 4.0, 8.0}) {
      MicroscopeOptics o = base;
      o.pinhole_radius_um = 0.5 * au * airy_unit_um(o.na, o.emission_nm);
      const GaussianPsf psf = gaussian_psf(o, PsfModel::ConfocalParaxial);
      const double nonparaxial = gaussian_psf(o, PsfModel::ConfocalNonparaxial).lateral_um;
      if (au <= 1.0) {
        EXPECT_GT(psf.lateral_um, last_lateral) << au;
      }
      EXPECT_LT(psf.lateral_um, 1.02 * open.lateral_um) << au;
      EXPECT_GT(psf.axial_um, last_axial) << au;
      EXPECT_LT(psf.axial_um, open.axial_um) << au;
      EXPECT_GE(nonparaxial, last_nonparaxial)
          << au;  // equal once exp() of the pinhole overflows the difference
      last_lateral = psf.lateral_um;
      last_axial = psf.axial_um;
      last_nonparaxial = nonparaxial;
    }
  }
}

TEST(PsfFromOptics, WidthsScaleWithTheWavelengthAndThePinhole) {
  for (const MicroscopeOptics& o : cases(1.0)) {
    MicroscopeOptics twice = o;
    twice.excitation_nm *= 2;
    twice.emission_nm *= 2;
    twice.pinhole_radius_um *= 2;
    for (PsfModel m : {PsfModel::WidefieldParaxial, PsfModel::WidefieldNonparaxial,
                       PsfModel::ConfocalParaxial, PsfModel::ConfocalNonparaxial}) {
      const GaussianPsf a = gaussian_psf(o, m), b = gaussian_psf(twice, m);
      EXPECT_NEAR(b.lateral_um / a.lateral_um, 2.0, 1e-9);
      EXPECT_NEAR(b.axial_um / a.axial_um, 2.0, 1e-9);
    }
  }
}

TEST(PsfFromOptics, OutOfRangeInputsAreRefused) {
  const MicroscopeOptics good{1.4, 1.518, 561, 615, 0.27};
  const auto refused = [](MicroscopeOptics o, PsfModel m, const char* what) {
    EXPECT_THAT([&] { gaussian_psf(o, m); },
                testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr(what)))
        << what;
  };
  MicroscopeOptics o = good;
  o.na = 1.6;
  refused(o, PsfModel::ConfocalParaxial, "NA must be > 0 and below the refractive index");
  o = good;
  o.refractive_index = 0.5;
  refused(o, PsfModel::WidefieldNonparaxial, "refractive index must be >= 1");
  o = good;
  o.emission_nm = 0;
  refused(o, PsfModel::WidefieldParaxial, "emission wavelength");
  o = good;
  o.excitation_nm = std::nan("");
  refused(o, PsfModel::ConfocalNonparaxial, "excitation wavelength");
  o = good;
  o.pinhole_radius_um = -1;
  refused(o, PsfModel::ConfocalNonparaxial, "pinhole radius must be >= 0");
  o.pinhole_radius_um = 0;
  refused(o, PsfModel::ConfocalParaxial, "needs a pinhole radius > 0");
  EXPECT_NO_THROW(gaussian_psf(o, PsfModel::ConfocalNonparaxial));
  EXPECT_NEAR(airy_unit_um(1.4, 615), 0.5359286, 1e-6);
}

}  // namespace
}  // namespace pinhole::acquisition
