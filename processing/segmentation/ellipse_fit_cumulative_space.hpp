#pragma once

// The report's cumulative space: the three families of section ellipses of
// one object drawn into a grid `supersample` times finer than the voxels
// along each axis, and combined cell by cell, by union or by intersection.
//
// Each family gives a cell a value: 255 deep inside its ellipse, 0 outside,
// and across the edge a ramp in the cell centre's distance from the ellipse
// (first-order: the conic's value over its gradient) two of the largest
// cell sides wide; union takes the largest of the three values, intersection the
// smallest. A cell is in when its value is >= 128 (its centre inside the
// combined ellipses), and the marching cubes at 127.5 on the ramps puts the
// surface where the ellipses' edges are, to a fraction of a cell.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "pinhole/processing/ellipse_fit_measurer.hpp"
#include "segmentation/ellipse_fit_sections.hpp"

namespace pinhole::processing::segmentation {

using SectionFamily = std::vector<std::optional<SectionEllipse>>;

struct CumulativeSpace {
  std::array<int, 3> size{};         // cells along x, y, z
  std::array<double, 3> voxel_um{};  // the stack's voxel; a cell is voxel / supersample
  int supersample = 1;
  std::vector<std::uint8_t> value;  // x fastest; >= kCumulativeInside: in
  double cell_um(int axis) const { return voxel_um[std::size_t(axis)] / supersample; }
  // The centre of the index-th cell along axis, um, about the centre of the
  // box's voxel (0, 0, 0).
  double centre_um(int axis, int index) const {
    return ((index + 0.5) / supersample - 0.5) * voxel_um[std::size_t(axis)];
  }
};

inline constexpr std::uint8_t kCumulativeInside = 128;
// A byte a cell: an iso below the background makes the whole stack one
// object, whose space at supersample 4 would not fit in memory.
inline constexpr std::size_t kMaxCumulativeSpaceCells = std::size_t(1) << 30;

// families[a]: the box's sections across axis a (fit_sections()), one per
// plane. With spline each family is interpolated between its planes
// (SectionSpline); without, a plane's ellipse fills its slab (half a plane
// each side).
CumulativeSpace cumulative_space(const std::array<int, 3>& box_size,
                                 const std::array<double, 3>& voxel_um,
                                 const std::array<SectionFamily, 3>& families,
                                 EllipseCombine combine, bool spline, int supersample);

}  // namespace pinhole::processing::segmentation
