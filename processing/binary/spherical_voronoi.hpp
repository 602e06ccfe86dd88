#pragma once

#include <array>
#include <vector>

namespace pinhole::processing::binary {

using UnitVector = std::array<double, 3>;

// Solid angle (steradians) of each point's cell in the spherical Voronoi
// diagram of points (distinct unit vectors): the directions nearer to it than
// to any other point. The cells tile the sphere. Each cell must lie within
// 80 degrees of its point (true of any set with a point in every open
// hemisphere's middle, such as one holding each point's opposite and spread
// like lattice steps); throws std::invalid_argument otherwise.
std::vector<double> spherical_voronoi_areas(const std::vector<UnitVector>& points);

}  // namespace pinhole::processing::binary
