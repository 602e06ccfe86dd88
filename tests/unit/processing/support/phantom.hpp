#pragma once

// Analytic phantoms for the measurer's tests: ellipsoids (any orientation,
// optionally hollow) sampled with partial volume, blurred by a Gaussian PSF,
// optionally photon-noisy, quantised to 8 or 16 bits. Ground truth is analytic.

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "pinhole/processing/grid.hpp"

namespace pinhole::processing::testing {

using Mat3 = std::array<std::array<double, 3>, 3>;

Mat3 identity();
// Rotation taking the body axes to world axes, from a unit quaternion drawn
// uniformly (so orientations are uniform on SO(3)).
Mat3 random_rotation(std::mt19937_64& rng);

struct Ellipsoid {
  std::array<double, 3> center_um{};
  std::array<double, 3> semi_axes_um{1, 1, 1};
  Mat3 rotation = identity();  // body -> world
  bool subtract = false;       // carve this ellipsoid out of the ones before it
  // Inside test: sum over body axes of (coordinate / semi-axis)^2 < 1.
  double normalized_radius(const std::array<double, 3>& p_um) const;
};

double ellipsoid_volume(const std::array<double, 3>& semi_axes_um);
// Exact (Legendre form with incomplete elliptic integrals).
double ellipsoid_area(const std::array<double, 3>& semi_axes_um);

struct PhantomSpec {
  int width = 64, height = 64, depth = 32;
  double pixel_x_um = 0.1946, pixel_y_um = 0.1946;
  double step_z_um = 0.2622;       // used when z_um is empty
  std::vector<double> z_um;        // optional: exact (non-uniform) slice positions
  double background = 10, plateau = 250;
  double psf_sigma_xy_um = 0, psf_sigma_z_um = 0;  // Gaussian blur (0 = none)
  int supersampling = 4;           // per axis, for the partial-volume integral
  double photons_at_plateau = 0;   // > 0: Poisson noise, scaled so plateau = this many photons
  // PMT excess noise factor (variance gain over pure Poisson, ~1.2 for a
  // PMT): each photon's gain is Gamma-distributed with 1 / (F - 1) as shape.
  double excess_noise_factor = 1.0;
  std::uint64_t noise_seed = 1;
  int bits = 8;
};

struct Phantom {
  Grid grid;
  std::vector<double> z_um;               // per slice
  std::vector<std::vector<std::uint8_t>> slices8;
  std::vector<std::vector<std::uint16_t>> slices16;
  std::vector<double> coverage;  // blurred fraction in [0, 1], x fastest (for tests)
  // Standard deviation of the blur actually applied (discrete kernel plus the
  // partial-volume box), per axis, in um: what a measurer should be told.
  std::array<double, 3> blur_sigma_um{};
  double z_at(int k) const { return z_um[k]; }
};

// What render() samples: any solid with an inside test and a lower bound on
// the distance to its surface (voxels farther than that are wholly in or out,
// so only the others are supersampled). shapes.hpp has more than ellipsoids.
struct Body {
  virtual ~Body() = default;
  virtual bool inside(const std::array<double, 3>& p_um) const = 0;
  virtual double surface_distance_bound(const std::array<double, 3>& p_um) const = 0;
};

Phantom render(const PhantomSpec& spec, const Body& body);
// Renders the union of the (non-subtracting) ellipsoids minus the subtracting ones.
Phantom render(const PhantomSpec& spec, const std::vector<Ellipsoid>& objects);

}  // namespace pinhole::processing::testing
