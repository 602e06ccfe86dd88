#pragma once

// Measuring a cumulative space: the volume by counting (the cells in times a
// cell's volume, as the report's cumulative space is a voxel model), the area
// from pinhole's marching-cubes measurer run on the space's values at 127.5
// (their ramps put the surface where the ellipses' edges are; a 0/255 mask's
// surface would zigzag through the cells and overstate the area).

#include <array>
#include <cstdint>

#include "segmentation/ellipse_fit_cumulative_space.hpp"

namespace pinhole::processing::segmentation {

struct SpaceMeasurement {
  std::uint64_t cells = 0;  // cells in
  double volume_um3 = 0;    // cells * cell volume
  double area_um2 = 0;      // of the marching-cubes surface at 127.5, all its shells
  // Of the cells in, um about the centre of the box's voxel (0, 0, 0).
  std::array<double, 3> centroid_um{}, bbox_min_um{}, bbox_max_um{};
};

SpaceMeasurement measure_space(const CumulativeSpace& space);

}  // namespace pinhole::processing::segmentation
