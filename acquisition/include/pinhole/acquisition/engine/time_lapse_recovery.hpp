#pragma once
// A time-lapse whose process died: every complete point back. The points
// folder (OUT/NAME.points) holds each finished point's stack and report; the
// series' report beside it (written after every point) their times and
// tracks. Recovery finishes the point that was in flight as an interrupted
// scan (its stack is incomplete and stays out of the series), joins the
// complete points into OUT/NAME.ome.tif with a T dimension, and writes the
// series' report (state "interrupted") and OUT/NAME.tracks.csv.

#include <filesystem>
#include <nlohmann/json.hpp>

namespace pinhole::acquisition {

struct RecoveredTimeLapse {
  int points_recovered = 0;  // complete points in the joined stack
  int points_planned = 0;
  bool in_flight_recovered = false;  // a partial point stack was finished (incomplete, left out)
  std::filesystem::path stack_path;  // empty when no point was complete
  std::filesystem::path report_path;
  std::filesystem::path csv_path;
  nlohmann::json report;
};

// Whether `path` is a time-lapse's points folder (NAME.points with NAME.report.json beside it).
bool is_time_lapse_points_dir(const std::filesystem::path& path);

// std::invalid_argument when `points_dir` is not one.
RecoveredTimeLapse recover_time_lapse(const std::filesystem::path& points_dir);

}  // namespace pinhole::acquisition
