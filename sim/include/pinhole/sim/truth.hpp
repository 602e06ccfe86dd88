#pragma once
// Ground truth of a specimen: volume, surface area and centroid of every
// compartment and of every whole object, exact where a closed form exists and
// by high-order numerical integration otherwise (ellipsoid areas, irregular
// surfaces).

#include <array>
#include <string>
#include <vector>

#include "pinhole/drivers/instrument_knowledge.hpp"
#include "pinhole/sim/specimen.hpp"

namespace pinhole::sim {

// The record type is the drivers' neutral one, so that reports need not
// include the simulator.
using TruthRecord = drivers::GroundTruth;

struct SurfaceTruth {
  double volume_um3 = 0.0;
  double area_um2 = 0.0;
  Vec3 centroid_um{};
};
SurfaceTruth surface_truth(const Surface& surface);

// One record per (compartment, dye), plus one union record (dye "") per object.
std::vector<TruthRecord> specimen_truth(const Specimen& specimen);

}  // namespace pinhole::sim
