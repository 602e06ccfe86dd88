#pragma once
// The report's Tables 1-5 measured on the simulated data sets the report's
// way (a fixed threshold, with or without the 3x3 median, exact or midpoint
// vertices, larger- or smaller-volume configuration, no blur correction),
// the report's other methods on the same data, and pinhole's default
// pipeline on it.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "datasets.hpp"
#include "measure_runs.hpp"
#include "progress_line.hpp"
#include "report_1998.hpp"
#include "table.hpp"

namespace pinhole::reproduce {

struct MeasuredReportTable {
  const ReportTable* report = nullptr;
  const DataSet* data = nullptr;
  std::array<std::array<Reading, 2>, 2> ours{};  // [configuration][vertices], as the report's cells
  std::string command;                           // with the choices as "exact|midpoint"
};

// The options of one cell: --iso, --prefilter median-2d|none, --vertices, --ambiguity, no blur
// correction.
Options report_way_options(double threshold, bool median, Vertices vertices,
                           Configuration configuration);

MeasuredReportTable measure_report_table(const ReportTable& table, const DataSet& data);
Table layout_report_table(const MeasuredReportTable& measured);

// A method on a data set: dividing cubes, the ellipse fit, the default pipeline.
struct MethodRow {
  const DataSet* data = nullptr;
  std::string method;  // what it is, for people
  Options options;
  Reading reading;
  std::optional<double> clipped_pct;  // the default pipeline's rows: clipped_share_pct at its level
};

// The report's other methods on the data of Tables 2 and 4: dividing cubes
// and the ellipse fit's cumulative space, at the report's threshold.
std::vector<MethodRow> measure_other_methods(const DataSet& bright, const DataSet& dim);
Table layout_other_methods(const std::vector<MethodRow>& rows);

// pinhole's default pipeline (auto iso, gaussian-3d, the blur corrected with
// the simulator's PSF) on each data set.
MethodRow measure_default_pipeline(const DataSet& data);
Table layout_default_pipeline(const std::vector<MethodRow>& rows);

}  // namespace pinhole::reproduce
