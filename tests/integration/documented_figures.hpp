#pragma once
// The figures the docs quote from the example plans' reports, each with the
// scan and the report value it was read from, so that a test re-running the
// plans fails when a quoted figure goes stale. A figure holds when the value
// rounds to it: it is within half a unit of its last written digit.

#include <filesystem>
#include <string>
#include <vector>

namespace pinhole::test {

struct ReportValue {
  std::string scan;  // the report NAME.report.json of this scan
  // Keys from the report's root separated by '.'; a list entry by its index
  // (`objects[0]`) or by one of its fields (`error_pct[truth=bead-1/whole]`).
  std::string path;
};

struct DocumentedFigure {
  std::string doc;      // relative to the source tree, e.g. docs/scan-plans.md
  std::string pattern;  // a regex over the doc's text, one capture group per value
  std::vector<ReportValue> values;
};

// The figures quoted from the example plan `plan` (config/scans/PLAN.yaml).
std::vector<DocumentedFigure> documented_figures(const std::string& plan);

// Checks every figure quoted from `plan` against the reports in `reports_dir`
// (gtest expectations naming the doc and the figure). Returns how many
// figures were checked.
int expect_documented_figures(const std::string& plan, const std::filesystem::path& source_dir,
                              const std::filesystem::path& reports_dir);

}  // namespace pinhole::test
