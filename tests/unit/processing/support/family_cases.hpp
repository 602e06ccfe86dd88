#pragma once

// The cases of the shape-family sweep (shape_families_sweep_test.cpp): tori,
// unions of two overlapping balls, small balls, the report's bead, small
// ellipsoids, and fields holding one of each of the first three, under the
// accuracy sweep's confocal PSF, on the report's voxels at a single pass's
// z step (0.2622 um) and a dual pass's (0.1311 um) alternately, noise-free or
// at a few photons per plateau voxel (8 bits, the plateau at 120 then, else
// at 250). Truth is analytic.

#include <array>
#include <memory>
#include <random>
#include <vector>

#include "support/phantom.hpp"
#include "support/shapes.hpp"

namespace pinhole::processing::testing {

enum class Family { Tori, BallPairs, SmallBalls, Bead, Ellipsoids, Fields };
const char* family_name(Family family);

struct TruthObject {
  std::array<double, 3> center_um{};  // for matching: within the object's own cell
  double volume_um3 = 0, area_um2 = 0;
  double cell_x0_um = 0, cell_x1_um = 0;  // the object's cell along x (fields)
};

struct FamilyCase {
  PhantomSpec spec;
  std::vector<std::unique_ptr<Body>> bodies;  // rendered as one field
  std::vector<TruthObject> truth;
};

// Case `index` of a family; photons_lo/hi = 0: noise-free. The same
// arguments give the same case, draw for draw.
FamilyCase family_case(Family family, int index, double photons_lo, double photons_hi);

}  // namespace pinhole::processing::testing
