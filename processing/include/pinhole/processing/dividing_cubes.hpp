#pragma once

#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/slice.hpp"

namespace pinhole::processing {

// The 1998 report's other measurement: dividing cubes (docs/measurement.md,
// "Dividing cubes"). Each cube of 8 samples that straddles the level is
// divided as an octree, the trilinear interpolant of its corners deciding,
// down to an edge of 1 / 2^levels of the voxel's; a smallest cube that still
// straddles is inside when its centre is. Volume: the inside cubes. Area: the
// faces between inside and outside cubes, and those on the stack's border
// (the object is cut there). It converges in volume, not in area: a ball's
// faces add up to about 1.5 times its area at every size.
inline constexpr int kMaxDividingLevels = 6;

struct DividingCubesSettings {
  double iso = 0;               // grey values; a sample >= iso is in. Required: no auto level
  int levels = 4;               // the smallest cube's edge is 1 / 2^levels of a voxel edge, 0..6
  double min_object_um3 = 0.0;  // smaller objects are counted, not listed
  double axial_scale = 1.0;     // multiplies z distances (refractive-index mismatch)
};

// 1 / 2^levels: the smallest cube's edge in voxel edges.
double min_cube_fraction(int levels);
// The levels whose min_cube_fraction() is fraction (1, 0.5, ..., 1/64); empty
// for any other value.
std::optional<int> levels_for_min_cube(double fraction);

std::string to_string(const DividingCubesSettings& settings);
std::ostream& operator<<(std::ostream& os, const DividingCubesSettings& settings);

// Measures every object of a z-stack with dividing cubes while its slices
// arrive in z order. Memory: two slices and, per slab, the straddling cubes'
// faces towards the next slab, never the whole stack.
//
// Objects: the inside smallest cubes joined through shared faces (6-connected
// at the smallest cube's size). Per object, as ObjectMeasurement: volume_um3
// and enclosed_volume_um3 (equal: cavities are not told apart), area_um2
// (every exposed face, a cavity's too), centroid and bounding box of the
// inside cubes, voxels (samples >= iso whose corner cube is in the object),
// sphericity, touches_border (an inside cube on the border of the samples'
// hull: the object is cut there), closed. The stack is not padded: what is
// measured lies between the first and last sample of every axis.
class DividingCubesMeasurer {
 public:
  // Throws std::invalid_argument on an unusable grid or settings (width,
  // height or depth < 2, non-positive pixel size, non-finite iso, levels
  // outside 0..6, ...).
  DividingCubesMeasurer(Grid grid, DividingCubesSettings settings);
  ~DividingCubesMeasurer();
  DividingCubesMeasurer(DividingCubesMeasurer&&) noexcept;
  DividingCubesMeasurer& operator=(DividingCubesMeasurer&&) noexcept;

  // grid_index: the next one, 0, 1, 2, ... (z order); z_um: that slice's z.
  // Copies the pixels. Throws std::invalid_argument on wrong size, bits
  // mismatch, an index out of order, non-finite z, or z not above the
  // previous slice's.
  void push(int grid_index, double z_um, const SliceView& slice);

  bool complete() const;
  MeasurementResult snapshot() const;  // live: what is measured so far
  MeasurementResult result() const;    // final; throws std::logic_error if !complete()
  const DividingCubesSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pinhole::processing
