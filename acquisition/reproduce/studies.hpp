#pragma once
// The studies behind the plots: the error against the threshold, against
// the voxel size (convergence), the dividing cubes' area against orientation
// and the smallest cube, and the volume of a live scan against the slices
// acquired. Each gives its points (for the plot) and a table.

#include <string>
#include <vector>

#include "datasets.hpp"
#include "measure_runs.hpp"
#include "reproduce_plan.hpp"
#include "table.hpp"

namespace pinhole::reproduce {

// One curve of a plot: a label and its points.
struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  bool points_only = false;  // markers without a line (the report's own numbers)
  bool line_only = false;    // a dashed line without markers (a reference, e.g. the truth)
};

// Error against threshold: the bead's volume and area errors over the
// sweep's levels, one threshold series (one pass) per data set and filter.
struct ThresholdSweep {
  std::vector<Series> volume_error;  // % against the iso level
  std::vector<Series> area_error;
  Table table;
};
ThresholdSweep sweep_thresholds(const DataSet& bright, const DataSet& dim,
                                const std::vector<double>& levels);

// Error against voxel size: the raw iso-surface (the report's way at the
// half maximum) and the default pipeline, one data set per voxel size.
struct Convergence {
  std::vector<Series> volume_error;  // % against the lateral voxel edge in um
  std::vector<Series> area_error;
  Table table;
};
Convergence measure_convergence(const std::vector<DataSet>& voxel_sizes);

// The dividing cubes' errors against the smallest cube, one series per orientation.
struct DividingStudy {
  std::vector<Series> area_error;  // % against the smallest cube's edge in voxel edges
  std::vector<Series> volume_error;
  Table table;
};
DividingStudy measure_dividing_cubes(const DataSet& field,
                                     const std::vector<Orientation>& orientations,
                                     const std::vector<int>& levels);

// The live scan's volume against the frames acquired.
struct LiveStudy {
  std::vector<Series> volume;  // um3 against frames
  double truth_um3 = 0;
  Table table;
};
LiveStudy live_study(const DataSet& live);

}  // namespace pinhole::reproduce
