#pragma once
// The table `pinhole scan` prints after a list of scans: one row per measured
// object of every scan (its iso, volume, area and, on the simulator, the error
// against truth), so a gain or threshold series reads at a glance.

#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pinhole::cli {

struct SeriesEntry {
  std::string name;
  std::string state = "not run";  // the scan's state, or "not run" when the series stopped before it
  nlohmann::json report;          // null when not run
};

void print_series_summary(std::FILE* out, const std::string& series, const std::vector<SeriesEntry>& entries);

}  // namespace pinhole::cli
