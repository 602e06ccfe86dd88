#pragma once
// A specimen that changes with the simulator's clock: an osmotic challenge
// swells every cell and lets it regulate back, the pericellular capsule
// following only part of the change, while every object drifts slowly.
//
// The volume of each cell relative to its volume before the challenge, at
// s = t - at_s seconds after it, is
//
//     1 + (1 - exp(-s / swell_time_constant_s))
//           * (regulated + (swell - regulated) * exp(-s / regulation_time_constant_s))
//
// (1 before it): a rise towards +swell with the first time constant, then
// regulatory volume decrease towards +regulated with the second. A cell's
// semi-axes scale by the cube root of it: a chondron's cell, and an ellipsoid
// (a cell without a capsule); a chondron's capsule's outer surface by the cube
// root of 1 + capsule_coupling times the cell's change, so it deforms less.
// Beads keep their size. The renderer sees the specimen posed at the middle
// of each time_step_s of the clock.

#include <optional>

#include "pinhole/drivers/config_node.hpp"

namespace pinhole::sim {

struct OsmoticChallenge {
  double at_s = 0.0;
  double swell = 0.25;      // fraction: +25 %
  double regulated = 0.05;  // fraction it regulates back towards
  double swell_time_constant_s = 60.0;
  double regulation_time_constant_s = 300.0;
  double capsule_coupling = 0.3;
  // The cell's volume relative to before the challenge.
  double volume_factor(double t_s) const;
  // The largest volume_factor over all times (the capsule must stay outside the cell then too).
  double peak_volume_factor() const;
};

struct TimeCourse {
  std::optional<OsmoticChallenge> challenge;
  double drift_um_per_s = 0.0;  // every object's speed, in a seeded direction of the focal plane
  double time_step_s = 1.0;
  bool changes() const { return challenge || drift_um_per_s > 0.0; }
};

// Reads `osmotic_challenge`, `drift_um_per_s` and `time_step_s` of a specimen file.
TimeCourse read_time_course(const drivers::ConfigNode& root);

}  // namespace pinhole::sim
