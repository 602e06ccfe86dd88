#pragma once

// The phantoms of the accuracy sweep (measure_accuracy_sweep_test.cpp), one
// case at a time, shared with the diagnosis tool (measure_accuracy_diagnosis.cpp)
// so that both see the same 64 cases of a row, draw for draw.

#include <cmath>
#include <random>

#include "support/phantom.hpp"

namespace pinhole::processing::testing {

inline const double kSweepFwhm = 2 * std::sqrt(2 * std::log(2.0));
// A confocal PSF: lateral FWHM 0.25 um, axial 0.70 um.
inline const double kSweepPsfXy = 0.25 / kSweepFwhm, kSweepPsfZ = 0.70 / kSweepFwhm;

struct SweepRowShape {
  double step_z_um;
  double max_ratio;  // longest / shortest semi-axis (1 = balls)
  bool bead = false;  // the report's 15 um bead instead of 2-3 um semi-axes
  double photons_lo = 0, photons_hi = 0;  // photons in the interior (0: noise-free)
  int noise_draw = 0;  // > 0: the same cases under another draw of the noise
};

struct SweepCase {
  Ellipsoid ellipsoid;
  PhantomSpec spec;
};

// Case (centre, orientation) of a row; rng and u advance exactly as the
// sweep's loop over centre 0..7, orientation 0..7 expects.
inline SweepCase sweep_case(const SweepRowShape& row, int centre, int orientation,
                            std::mt19937_64& rng, std::uniform_real_distribution<double>& u) {
  // Shortest semi-axis >= 10 lateral voxels; longest up to max_ratio x that.
  const double shortest = row.bead ? 7.5 : 2.0 + u(rng);
  Ellipsoid e;
  const double ratio = 1 + (row.max_ratio - 1) * (orientation + u(rng)) / 8.0;
  e.semi_axes_um = {shortest * ratio, shortest * (1 + (ratio - 1) * u(rng)), shortest};
  e.rotation = random_rotation(rng);
  PhantomSpec spec;
  spec.step_z_um = row.step_z_um;
  spec.psf_sigma_xy_um = kSweepPsfXy;
  spec.psf_sigma_z_um = kSweepPsfZ;
  spec.supersampling = 3;
  if (row.photons_hi > 0) {
    spec.photons_at_plateau = row.photons_lo + (row.photons_hi - row.photons_lo) * u(rng);
    spec.excess_noise_factor = 1.2;  // PMT
    spec.noise_seed = 1000 * centre + orientation + 1 + 100000 * std::uint64_t(row.noise_draw);
  }
  double extent[3];
  for (int i = 0; i < 3; ++i) {
    double s2 = 0;
    for (int j = 0; j < 3; ++j) s2 += std::pow(e.rotation[i][j] * e.semi_axes_um[j], 2);
    extent[i] = std::sqrt(s2) + 1.2;  // margin for the blur
  }
  spec.width = int(std::ceil(2 * extent[0] / spec.pixel_x_um)) + 2;
  spec.height = int(std::ceil(2 * extent[1] / spec.pixel_y_um)) + 2;
  spec.depth = int(std::ceil(2 * extent[2] / spec.step_z_um)) + 2;
  // Random sub-voxel centre.
  e.center_um = {extent[0] + u(rng) * spec.pixel_x_um, extent[1] + u(rng) * spec.pixel_y_um,
                 extent[2] + u(rng) * spec.step_z_um};
  return {e, spec};
}

}  // namespace pinhole::processing::testing
