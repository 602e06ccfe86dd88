#include <cmath>

#include <gtest/gtest.h>

#include "pinhole/sim/truth.hpp"

namespace pinhole::sim {
namespace {

TEST(Truth, SphereIsExact) {
  Surface s;
  s.semi_axes_um = {7.5, 7.5, 7.5};
  const SurfaceTruth t = surface_truth(s);
  EXPECT_NEAR(t.volume_um3, 1767.145867, 1e-5);
  EXPECT_NEAR(t.area_um2, 706.858347, 1e-5);
}

TEST(Truth, SpheroidAreaMatchesClosedForm) {
  // Prolate spheroid a = b = 2, c = 5: A = 2 pi a^2 (1 + c/(a e) asin e), e = sqrt(1 - a^2/c^2).
  Surface s;
  s.semi_axes_um = {2, 2, 5};
  s.rotation = rotation_from_degrees({20, 35, 50});
  const double a = 2, c = 5, e = std::sqrt(1 - a * a / (c * c));
  const double area = 2 * M_PI * a * a * (1 + c / (a * e) * std::asin(e));
  const SurfaceTruth t = surface_truth(s);
  EXPECT_NEAR(t.area_um2 / area, 1.0, 1e-9);
  EXPECT_NEAR(t.volume_um3 / (4.0 / 3.0 * M_PI * a * a * c), 1.0, 1e-9);
}

TEST(Truth, IrregularSurfaceVolumeAgreesWithMonteCarlo) {
  Surface s;
  s.semi_axes_um = {3, 2, 1.5};
  s.perturbation = RadialPerturbation::random(0.15, 42);
  const SurfaceTruth t = surface_truth(s);
  // Stratified grid count of points inside.
  const int n = 120;
  int inside = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 p{(i + 0.5) / n * 8 - 4, (j + 0.5) / n * 6 - 3, (k + 0.5) / n * 5 - 2.5};
        const Vec3 u{p[0] / 3, p[1] / 2, p[2] / 1.5};
        const double r = norm(u);
        if (r <= s.perturbation.factor((1.0 / r) * u)) ++inside;
      }
  const double volume = inside * (8.0 * 6.0 * 5.0) / (double(n) * n * n);
  EXPECT_NEAR(t.volume_um3 / volume, 1.0, 0.005);
  // Irregularity adds area over the plain ellipsoid of the same volume... at least it differs.
  Surface plain = s;
  plain.perturbation = {};
  EXPECT_NE(surface_truth(plain).area_um2, t.area_um2);
}

}  // namespace
}  // namespace pinhole::sim
