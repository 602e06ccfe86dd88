#pragma once
// Ground truth of a specimen: volume, surface area and centroid of every
// compartment and of every whole object, exact where a closed form exists and
// by high-order numerical integration otherwise (ellipsoid areas, irregular
// surfaces).

#include <array>
#include <string>
#include <vector>

#include "pinhole/sim/specimen.hpp"

namespace pinhole::sim {

struct TruthRecord {
  std::string object;       // e.g. "bead-1"
  std::string compartment;  // e.g. "whole", "layer-2", "cell", "capsule", "chondron"
  std::string dye;          // dye name, or "" for a union of compartments
  double volume_um3 = 0.0;
  double area_um2 = 0.0;
  std::array<double, 3> centroid_um{};  // true coordinates, image frame
};

struct SurfaceTruth {
  double volume_um3 = 0.0;
  double area_um2 = 0.0;
  Vec3 centroid_um{};
};
SurfaceTruth surface_truth(const Surface& surface);

// One record per (compartment, dye), plus one union record (dye "") per object.
std::vector<TruthRecord> specimen_truth(const Specimen& specimen);

}  // namespace pinhole::sim
