#pragma once
// What pinhole reproduce simulates and measures, full or --quick: the
// report's two bead data sets (a bright one at a high PMT voltage, a dim
// one), the dual-pass 140-slice scan measured live, the bead at several
// voxel sizes, and a field of ellipsoids at several orientations.

#include <filesystem>
#include <string>
#include <vector>

#include "datasets.hpp"

namespace pinhole::reproduce {

// An ellipsoid of the orientation study: its name and yaw, pitch, roll.
struct Orientation {
  std::string name;   // e.g. "pitch-45"
  std::string label;  // e.g. "pitch 45 deg"
  std::array<double, 3> degrees{};
};

struct ReproducePlan {
  bool quick = false;
  DataSetSpec bright;  // Tables 1-3
  DataSetSpec dim;     // Tables 4-5
  DataSetSpec live;    // the dual-pass 2 x 70 scan of the bright set, measured as it is taken
  std::vector<DataSetSpec> voxel_sizes;  // the bead at several voxels, coarse to fine
  DataSetSpec orientations;              // the ellipsoid field
  std::vector<Orientation> orientation_list;
  std::array<double, 3> ellipsoid_semi_axes_um{};
  std::vector<int> dividing_levels;  // smallest cube 1/2^L of a voxel edge
  std::vector<double> sweep_levels;  // the threshold sweep's iso levels
};

// Writes the specimens the plan needs beyond the shipped bead into
// DIR/inputs/specimens and returns the plan.
ReproducePlan make_plan(bool quick, const Paths& paths);

}  // namespace pinhole::reproduce
