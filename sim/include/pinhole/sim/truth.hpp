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

// Every object's surface truths, in the order of its surfaces.
using SpecimenSurfaceTruths = std::vector<std::vector<SurfaceTruth>>;
SpecimenSurfaceTruths surface_truths(const Specimen& specimen);

// The truth of `posed`, a copy of `base` whose surfaces may each be moved and
// scaled alike along their axes about their centres (as posed_at does): such a
// surface's truth follows from base's exactly (volume s^3, area s^2, centroid
// s times as far from the centre), so a time course need not integrate it again;
// a surface changed in any other way is integrated anew.
std::vector<TruthRecord> specimen_truth(const Specimen& posed, const Specimen& base,
                                        const SpecimenSurfaceTruths& base_truths);

}  // namespace pinhole::sim
