#pragma once

// Solids beyond ellipsoids for the phantoms (phantom.hpp's Body), with their
// analytic volume and area: tori (a surface with negative Gaussian curvature
// on its inner side) and unions of two overlapping balls (a concave waist
// where the two spheres meet), and several of them in one field.

#include <array>
#include <vector>

#include "support/phantom.hpp"

namespace pinhole::processing::testing {

// Ring radius R (centre to the tube's centre line) and tube radius r < R;
// the ring's axis is the body z axis.
struct Torus final : Body {
  std::array<double, 3> center_um{};
  double ring_um = 4, tube_um = 1.5;
  Mat3 rotation = identity();  // body -> world
  bool inside(const std::array<double, 3>& p_um) const override;
  double surface_distance_bound(const std::array<double, 3>& p_um) const override;
  double volume_um3() const;  // 2 pi^2 R r^2
  double area_um2() const;    // 4 pi^2 R r
  // Largest half-extent along world axis `axis`.
  double half_extent_um(int axis) const;
};

// Two balls whose centres are closer than the sum of their radii and farther
// apart than their difference (neither inside the other).
struct BallPair final : Body {
  std::array<double, 3> center_a_um{}, center_b_um{};
  double radius_a_um = 2, radius_b_um = 2;
  bool inside(const std::array<double, 3>& p_um) const override;
  double surface_distance_bound(const std::array<double, 3>& p_um) const override;
  double volume_um3() const;  // two balls less their lens
  double area_um2() const;    // two spheres less the caps inside the other ball
  double centre_distance_um() const;
};

// The union of separate bodies (each must stay clear of the others).
struct BodyField final : Body {
  std::vector<const Body*> parts;
  bool inside(const std::array<double, 3>& p_um) const override;
  double surface_distance_bound(const std::array<double, 3>& p_um) const override;
};

}  // namespace pinhole::processing::testing
