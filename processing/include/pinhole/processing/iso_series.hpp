#pragma once

#include <vector>

#include "pinhole/processing/streaming_measurer.hpp"

namespace pinhole::processing {

// Measures one stack at several iso levels in a single pass over its slices,
// for threshold-sensitivity tables: each level has its own streaming
// measurer (the same settings but the iso), fed the same slices as they
// arrive, so every level's result is bit-identical to a separate run at that
// level. Cost grows with the number of levels; memory stays a few slices per
// level.
class IsoSeriesMeasurer {
 public:
  // Throws std::invalid_argument when levels is empty, has a non-finite or
  // repeated level, or the grid/settings are unusable (StreamingMeasurer).
  IsoSeriesMeasurer(Grid grid, const MeasureSettings& settings, std::vector<double> levels);

  void push(int grid_index, double z_um, const SliceView& slice);
  bool complete() const;
  const std::vector<double>& levels() const { return levels_; }
  // One result per level, in the order given; result() throws
  // std::logic_error unless complete().
  std::vector<MeasurementResult> snapshot();
  std::vector<MeasurementResult> result() const;

 private:
  std::vector<double> levels_;
  std::vector<StreamingMeasurer> measurers_;
};

}  // namespace pinhole::processing
