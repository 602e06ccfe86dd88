// The spline between slices: the not-a-knot cubic reproduces polynomials up
// to its degree, and the section spline reproduces an ellipsoid's sections
// between the planes and its poles beyond them.
#include "segmentation/ellipse_fit_spline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/ellipsoid_sections.hpp"

namespace pinhole::processing::segmentation {
namespace {

using testing::Ellipsoid;
using testing::exact_section;

TEST(CubicSpline, ReproducesPolynomialsUpToItsDegree) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> c(-2, 2);
  for (int n = 1; n <= 12; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      // Degree 3 from four knots up, 2 from three, 1 from two, 0 from one.
      const int degree = std::min(3, n - 1);
      double k[4] = {c(rng), degree >= 1 ? c(rng) : 0, degree >= 2 ? c(rng) : 0,
                     degree >= 3 ? c(rng) : 0};
      auto p = [&](double t) { return k[0] + t * (k[1] + t * (k[2] + t * k[3])); };
      std::vector<double> y;
      for (int i = 0; i < n; ++i) y.push_back(p(i));
      const CubicSpline s(y);
      for (double t = -1; t <= n; t += 0.125)
        EXPECT_NEAR(s(t), p(t), 1e-9) << "n " << n << " t " << t;
    }
  }
}

TEST(CubicSpline, InterpolatesItsKnotsAndIsSmooth) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> v(-5, 5);
  std::vector<double> y(9);
  for (double& x : y) x = v(rng);
  const CubicSpline s(y);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(s(i), y[std::size_t(i)], 1e-12);
  // C1 and C2 at the inner knots: the one-sided derivatives of the two
  // pieces (second-order differences: h^2 f''' / 3 off on a cubic) agree.
  const double h = 1e-3;
  for (int i = 1; i < 8; ++i) {
    const double left = (3 * s(i) - 4 * s(i - h) + s(i - 2 * h)) / (2 * h);
    const double right = (-3 * s(i) + 4 * s(i + h) - s(i + 2 * h)) / (2 * h);
    EXPECT_NEAR(left, right, 2e-4) << "knot " << i;
    const double curvature_left =
        (2 * s(i) - 5 * s(i - h) + 4 * s(i - 2 * h) - s(i - 3 * h)) / (h * h);
    const double curvature_right =
        (2 * s(i) - 5 * s(i + h) + 4 * s(i + 2 * h) - s(i + 3 * h)) / (h * h);
    EXPECT_NEAR(curvature_left, curvature_right, 1e-3) << "knot " << i;
  }
}

TEST(SectionSpline, ReproducesAnEllipsoidsSectionsAndPoles) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> axis(1.0, 4.0);
  for (int trial = 0; trial < 30; ++trial) {
    Ellipsoid e;
    e.center_um = {10, 11, 9.3};
    e.semi_axes_um = {axis(rng), axis(rng), axis(rng)};
    e.rotation = testing::random_rotation(rng);
    const double step = 0.3 + 0.1 * (trial % 5);  // um between planes
    for (Axis a : {Axis::X, Axis::Y, Axis::Z}) {
      std::vector<std::optional<SectionEllipse>> planes;
      for (int p = 0; p * step < 20; ++p) planes.push_back(exact_section(e, a, p * step));
      const SectionSpline spline(planes);
      // Between the planes: the exact section (a quadratic shape, a linear centre).
      int first = 0;
      while (!planes[std::size_t(first)]) ++first;
      int last = first;
      while (last + 1 < int(planes.size()) && planes[std::size_t(last + 1)]) ++last;
      if (last - first < 2) continue;  // a parabola needs three planes
      for (double t = first; t <= last; t += 0.1) {
        const auto got = spline.at(t);
        const auto want = exact_section(e, a, t * step);
        ASSERT_TRUE(got && want) << "t " << t;
        EXPECT_NEAR(got->cu, want->cu, 1e-9);
        EXPECT_NEAR(got->cv, want->cv, 1e-9);
        EXPECT_NEAR(got->suu, want->suu, 1e-9);
        EXPECT_NEAR(got->suv, want->suv, 1e-9);
        EXPECT_NEAR(got->svv, want->svv, 1e-9);
      }
      // Beyond the end planes the cap ends at the pole, to the 1/64 plane the
      // extent is followed in.
      for (double beyond = 0.05; beyond <= 1.0; beyond += 0.05) {
        const double t = last + beyond;
        const bool inside = exact_section(e, a, t * step).has_value();
        const double margin = 1.0 / 64;
        if (exact_section(e, a, (t - margin) * step).has_value() ==
            exact_section(e, a, (t + margin) * step).has_value()) {
          EXPECT_EQ(spline.at(t).has_value(), inside) << "beyond " << beyond;
        }
      }
    }
  }
}

TEST(SectionSpline, HoldsAFlatEndForHalfAPlane) {
  SectionEllipse disc{0, 0, 4, 0, 4};
  const std::vector<std::optional<SectionEllipse>> planes = {std::nullopt, disc, disc,
                                                             disc,         disc, std::nullopt};
  const SectionSpline spline(planes);
  EXPECT_TRUE(spline.at(0.6).has_value());
  EXPECT_FALSE(spline.at(0.4).has_value());
  EXPECT_TRUE(spline.at(4.4).has_value());
  EXPECT_FALSE(spline.at(4.6).has_value());
  EXPECT_NEAR(spline.at(2.5)->suu, 4, 1e-12);
}

TEST(SectionSpline, RefusesNoSectionsOrGaps) {
  SectionEllipse disc{0, 0, 1, 0, 1};
  EXPECT_THROW(SectionSpline({std::nullopt, std::nullopt}), std::invalid_argument);
  EXPECT_THROW(SectionSpline({disc, std::nullopt, disc}), std::invalid_argument);
}

}  // namespace
}  // namespace pinhole::processing::segmentation
