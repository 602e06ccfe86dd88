#pragma once

// The boundary profiles of a stack: grid lines that cross the half-maximum
// of the smoothed data within a few tens of degrees of its normal, each with
// its raw samples near the crossing and what the fit needs to place them:
// the crossing, the normal and shape operator of the smoothed level set
// there, its gradient, and how far noise scatters the crossing.
//
// A line's window reaches 6 widths of the raw profile each side along the
// line (the width read from the smoothed profile's, less the smoothing), or
// half-way to the line's next crossing of the level if that is nearer; the
// line is taken only when the window reaches at least 3 widths each side,
// lies within the stack and the smoothing kernel reaches no border, so every
// sample belongs to one boundary.

#include <cstddef>
#include <vector>

#include "psf/smoothed_stack.hpp"

namespace pinhole::processing::psf {

struct EdgeProfile {
  int axis = 0;         // the grid line's axis (0 x, 1 y, 2 z)
  Vec3 crossing_um{};   // where the smoothed data cross the level
  Vec3 normal{};        // outward unit normal there (the data fall along it)
  Mat3 shape{};         // shape operator of the level set, tangent plane, convex > 0 (1/um)
  double gradient = 0;  // |grad s| at the crossing, grey levels per um
  // Variance (um^2) of the crossing's position along the normal from the
  // smoothed noise: var(s) / |grad s|^2.
  double locate_variance_um2 = 0;
  // The smoothing kernel's share at the line itself (left out of the field
  // the profile is placed in, which widens that field's kernel across the
  // line by 1 / (1 - share)).
  double own_share = 0;
  std::size_t first = 0, count = 0;  // its samples in Profiles::offset_um / value
  int cluster = 0;                   // block of about 1 um the crossing lies in
};

struct Profiles {
  std::vector<EdgeProfile> edges;
  // Per sample: its position along the line minus the crossing's (um), and
  // its raw value.
  std::vector<double> offset_um, value;
  int lateral = 0, axial = 0;  // edges along x or y, along z
  std::size_t clipped = 0;     // samples at the top of the range
  int clusters = 0;
};

struct ProfileSettings {
  double level = 0;     // the half-maximum (grey levels)
  double contrast = 0;  // plateau - background, for the windows
  double min_normal_cosine = 0.9;
  double noise_variance = 0;  // of the raw data at the level
  int max_profiles = 60000;   // every k-th beyond this, in grid order
};

Profiles collect_profiles(const RawStack& raw, const SmoothedStack& smoothed,
                          const ProfileSettings& settings);

}  // namespace pinhole::processing::psf
