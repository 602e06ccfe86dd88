#pragma once

// The dividing-cubes accuracy cases: balls and rotated ellipsoids on the 1998
// report's voxels (0.1946 x 0.1946 x 0.2622 um), noise-free partial volume,
// measured at the half maximum; and what axis-aligned faces add up to on an
// ellipsoid, the area dividing cubes tends to instead of the true one.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "support/dividing_phantom.hpp"
#include "support/phantom.hpp"

namespace pinhole::processing::testing {

struct DividingCase {
  Ellipsoid ellipsoid;
  PhantomSpec spec;
};

// A grid with 4 voxels of background all round the ellipsoid.
inline DividingCase dividing_case(const Ellipsoid& shape, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  DividingCase c;
  c.ellipsoid = shape;
  const double reach = *std::max_element(shape.semi_axes_um.begin(), shape.semi_axes_um.end());
  c.spec.width = c.spec.height = int(std::ceil(2 * reach / c.spec.pixel_x_um)) + 9;
  c.spec.depth = int(std::ceil(2 * reach / c.spec.step_z_um)) + 9;
  c.ellipsoid.center_um = {
      0.5 * (c.spec.width - 1) * c.spec.pixel_x_um + jitter(rng) * c.spec.pixel_x_um,
      0.5 * (c.spec.height - 1) * c.spec.pixel_y_um + jitter(rng) * c.spec.pixel_y_um,
      0.5 * (c.spec.depth - 1) * c.spec.step_z_um + jitter(rng) * c.spec.step_z_um};
  return c;
}

// Four balls (2 to 3.5 um) and four ellipsoids in random orientations.
inline std::vector<DividingCase> dividing_cases() {
  std::mt19937_64 rng(1998);
  std::vector<DividingCase> cases;
  for (double r : {2.0, 2.5, 3.0, 3.5}) {
    Ellipsoid e;
    e.semi_axes_um = {r, r, r};
    cases.push_back(dividing_case(e, rng));
  }
  for (std::array<double, 3> axes :
       {std::array<double, 3>{3.2, 2.2, 1.6}, {3.5, 1.8, 1.8}, {2.8, 2.8, 1.6}, {3.0, 2.0, 1.5}}) {
    Ellipsoid e;
    e.semi_axes_um = axes;
    e.rotation = random_rotation(rng);
    cases.push_back(dividing_case(e, rng));
  }
  return cases;
}

// Rotation by angle about a unit axis (body -> world).
inline Mat3 rotation_about(std::array<double, 3> axis, double angle) {
  const double norm = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  for (double& a : axis) a /= norm;
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  return {{{t * x * x + c, t * x * y - s * z, t * x * z + s * y},
           {t * x * y + s * z, t * y * y + c, t * y * z - s * x},
           {t * x * z - s * y, t * y * z + s * x, t * z * z + c}}};
}

// Faces normal to the axes that follow a smooth surface, however small, add
// up to the integral of |n_x| + |n_y| + |n_z|: for a convex body twice the
// sum of its shadows on the three coordinate planes. An ellipsoid's shadow
// along unit axis i is pi a b c sqrt(M_ii), M = R diag(1 / a^2) R^T (1.5 times
// the area for a ball).
inline double exposed_face_limit(const Ellipsoid& e) {
  const auto& a = e.semi_axes_um;
  double sum = 0;
  for (int i = 0; i < 3; ++i) {
    double m = 0;
    for (int k = 0; k < 3; ++k) m += e.rotation[i][k] * e.rotation[i][k] / (a[k] * a[k]);
    sum += std::sqrt(m);
  }
  return 2 * std::numbers::pi * a[0] * a[1] * a[2] * sum;
}

// The oblate ellipsoid of the orientation rows: 3.5 x 3.5 x 1.2 um, its flat
// faces turned from facing z (where cube faces follow them) to facing the
// cube's diagonal (1, 1, 1).
struct NamedOrientation {
  const char* name;
  Mat3 rotation;
};
inline std::vector<NamedOrientation> oblate_orientations() {
  const double to_diagonal = std::acos(1 / std::sqrt(3.0));
  return {{"flat faces along z", identity()},
          {"tilted 20 deg about x", rotation_about({1, 0, 0}, 20 * std::numbers::pi / 180)},
          {"tilted 45 deg about x", rotation_about({1, 0, 0}, std::numbers::pi / 4)},
          {"tilted 45 deg about y", rotation_about({0, 1, 0}, std::numbers::pi / 4)},
          {"flat faces along x", rotation_about({0, 1, 0}, std::numbers::pi / 2)},
          {"flat faces along (1,1,1)", rotation_about({-1, 1, 0}, to_diagonal)}};
}
inline Ellipsoid oblate(const Mat3& rotation) {
  Ellipsoid e;
  e.semi_axes_um = {3.5, 3.5, 1.2};
  e.rotation = rotation;
  return e;
}

// One case measured at the half maximum with the smallest cube 1 / 2^levels.
struct DividingErrors {
  double volume_pct = 0, area_pct = 0;
  double area_vs_limit_pct = 0;  // against exposed_face_limit()
  double volume_um3 = 0;
  int objects = 0;
};
inline DividingErrors dividing_errors(const Phantom& ph, const Ellipsoid& e, int levels) {
  DividingCubesSettings s;
  s.iso = 130;  // half-way between the phantoms' background 10 and plateau 250
  s.levels = levels;
  const MeasurementResult r = measure_dividing(ph, s);
  DividingErrors out;
  out.objects = int(r.objects.size());
  if (r.objects.empty()) return out;
  const ObjectMeasurement& o = r.objects[0];
  out.volume_um3 = o.volume_um3;
  out.volume_pct = 100 * (o.volume_um3 / ellipsoid_volume(e.semi_axes_um) - 1);
  out.area_pct = 100 * (o.area_um2 / ellipsoid_area(e.semi_axes_um) - 1);
  out.area_vs_limit_pct = 100 * (o.area_um2 / exposed_face_limit(e) - 1);
  return out;
}

}  // namespace pinhole::processing::testing
