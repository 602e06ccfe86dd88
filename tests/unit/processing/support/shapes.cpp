#include "support/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pinhole::processing::testing {
namespace {

using std::numbers::pi;

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

// Height of the cap of a ball of radius r that lies beyond the plane at
// distance `plane` from its centre.
double cap_height(double r, double plane) { return r - plane; }

// Distance from the tube's centre line.
double tube_distance(const Torus& t, const std::array<double, 3>& p) {
  const double d[3] = {p[0] - t.center_um[0], p[1] - t.center_um[1], p[2] - t.center_um[2]};
  double b[3];
  for (int i = 0; i < 3; ++i) b[i] = t.rotation[0][i] * d[0] + t.rotation[1][i] * d[1] + t.rotation[2][i] * d[2];
  return std::hypot(std::hypot(b[0], b[1]) - t.ring_um, b[2]);
}

}  // namespace

bool Torus::inside(const std::array<double, 3>& p) const { return tube_distance(*this, p) < tube_um; }

double Torus::surface_distance_bound(const std::array<double, 3>& p) const {
  return std::abs(tube_distance(*this, p) - tube_um);  // exact
}

double Torus::volume_um3() const { return 2 * pi * pi * ring_um * tube_um * tube_um; }
double Torus::area_um2() const { return 4 * pi * pi * ring_um * tube_um; }

double Torus::half_extent_um(int axis) const {
  // The ring's plane has normal n = the body z axis in world coordinates: its
  // extent along world axis e is R sqrt(1 - n_e^2) + r.
  const double n = rotation[std::size_t(axis)][2];
  return ring_um * std::sqrt(std::max(0.0, 1 - n * n)) + tube_um;
}

double BallPair::centre_distance_um() const { return distance(center_a_um, center_b_um); }

bool BallPair::inside(const std::array<double, 3>& p) const {
  return distance(p, center_a_um) < radius_a_um || distance(p, center_b_um) < radius_b_um;
}

// The union's surface lies on the two spheres, so the nearer sphere is no
// farther than it.
double BallPair::surface_distance_bound(const std::array<double, 3>& p) const {
  return std::min(std::abs(distance(p, center_a_um) - radius_a_um),
                  std::abs(distance(p, center_b_um) - radius_b_um));
}

double BallPair::volume_um3() const {
  const double d = centre_distance_um(), ra = radius_a_um, rb = radius_b_um;
  const double plane_a = (d * d + ra * ra - rb * rb) / (2 * d);  // from centre a
  const double ha = cap_height(ra, plane_a), hb = cap_height(rb, d - plane_a);
  const double lens = pi * ha * ha * (3 * ra - ha) / 3 + pi * hb * hb * (3 * rb - hb) / 3;
  return 4 * pi / 3 * (ra * ra * ra + rb * rb * rb) - lens;
}

double BallPair::area_um2() const {
  const double d = centre_distance_um(), ra = radius_a_um, rb = radius_b_um;
  const double plane_a = (d * d + ra * ra - rb * rb) / (2 * d);
  const double ha = cap_height(ra, plane_a), hb = cap_height(rb, d - plane_a);
  return 4 * pi * (ra * ra + rb * rb) - 2 * pi * (ra * ha + rb * hb);
}

bool BodyField::inside(const std::array<double, 3>& p) const {
  return std::any_of(parts.begin(), parts.end(), [&](const Body* b) { return b->inside(p); });
}

double BodyField::surface_distance_bound(const std::array<double, 3>& p) const {
  double bound = 1e300;
  for (const Body* b : parts) bound = std::min(bound, b->surface_distance_bound(p));
  return bound;
}

}  // namespace pinhole::processing::testing
