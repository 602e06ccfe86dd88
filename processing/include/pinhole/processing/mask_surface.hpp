#pragma once

// Marching cubes on a binary mask, the reference that binary stacks usually
// get: each slice binarised to 0 / 255 (in when value >= level) and measured
// by the StreamingMeasurer at iso 127.5 with no prefilter, so every vertex
// sits halfway between an in- and an out-voxel. On smooth objects its area
// reads about 9 % high (docs/measurement.md, "Binary masks"); its volume is
// about right.

#include <cstdint>
#include <vector>

#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/slice.hpp"
#include "pinhole/processing/streaming_measurer.hpp"

namespace pinhole::processing {

class MaskSurfaceMeasurer {
 public:
  // Slices step_z_um apart; throws std::invalid_argument as the
  // StreamingMeasurer does, or on a level that is not finite.
  MaskSurfaceMeasurer(Grid grid, double step_z_um, double level = 1);
  // In any order, as StreamingMeasurer::push; 8 or 16 bits.
  void push(int grid_index, const SliceView& slice);
  bool complete() const { return measurer_.complete(); }
  MeasurementResult result() const { return measurer_.result(); }

 private:
  Grid grid_;
  double step_z_um_;
  std::uint32_t threshold_;
  StreamingMeasurer measurer_;
  std::vector<std::uint8_t> mask_;
};

}  // namespace pinhole::processing
