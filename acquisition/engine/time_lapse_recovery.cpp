#include "pinhole/acquisition/engine/time_lapse_recovery.hpp"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

#include "pinhole/acquisition/engine/scan_recovery.hpp"
#include "pinhole/acquisition/report/time_lapse_report.hpp"
#include "pinhole/acquisition/storage/durable_file.hpp"
#include "pinhole/acquisition/storage/time_series_stack.hpp"

namespace pinhole::acquisition {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kPointsSuffix = ".points";

std::string series_name(const fs::path& points_dir) {
  const std::string folder = points_dir.filename().string();
  return folder.substr(0, folder.size() - std::string(kPointsSuffix).size());
}

fs::path series_report_path(const fs::path& points_dir) {
  return points_dir.parent_path() / (series_name(points_dir) + ".report.json");
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path.string() + ": cannot be read");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::invalid_argument(fmt::format("{}: not a report ({})", path.string(), e.what()));
  }
}

}  // namespace

bool is_time_lapse_points_dir(const fs::path& path) {
  const fs::path dir = path.filename().empty() ? path.parent_path() : path;
  const std::string folder = dir.filename().string();
  return fs::is_directory(dir) && folder.size() > std::string(kPointsSuffix).size() &&
         folder.ends_with(kPointsSuffix) && fs::exists(series_report_path(dir));
}

RecoveredTimeLapse recover_time_lapse(const fs::path& given) {
  const fs::path points_dir = given.filename().empty() ? given.parent_path() : given;
  if (!is_time_lapse_points_dir(points_dir)) {
    throw std::invalid_argument(points_dir.string() +
                                ": not a time-lapse's points folder (NAME.points beside "
                                "NAME.report.json)");
  }
  RecoveredTimeLapse r;
  r.report_path = series_report_path(points_dir);
  json report = read_json(r.report_path);
  if (report.value("schema", "") != "pinhole.time-lapse/1") {
    throw std::invalid_argument(r.report_path.string() + ": not a time-lapse report");
  }
  const std::string name = series_name(points_dir);
  r.points_planned = report["scan"].value("points_planned", 0);
  // The point in flight: finished as an interrupted scan, its incomplete stack kept out of the
  // series.
  for (const fs::path& partial : partial_stacks_in(points_dir)) {
    recover_scan(partial);
    r.in_flight_recovered = true;
  }
  // The points the series' report lists as completed: joined already (the
  // series died after its join, its point stacks perhaps gone), or joined now
  // from the point stacks that are there.
  json listed = json::array();
  std::vector<fs::path> listed_stacks;
  for (const json& p : report.value("points", json::array())) {
    if (p.value("state", "") != "completed") continue;
    listed.push_back(p);
    listed_stacks.push_back(points_dir /
                            fmt::format("{}-t{:03d}.ome.tif", name, p.at("point").get<int>()));
  }
  const fs::path joined_path = points_dir.parent_path() / (name + ".ome.tif");
  std::error_code ignored;
  fs::remove(fs::path(joined_path.string() + ".partial"), ignored);  // a join that died midway
  const std::optional<JoinedStack> joined = complete_joined_stack(joined_path);
  json points = json::array();
  std::vector<fs::path> stacks;
  if (joined && !listed.empty() && joined->points == static_cast<int>(listed.size())) {
    points = listed;
    stacks = listed_stacks;
  } else {
    std::vector<double> start_s;
    for (std::size_t i = 0; i < listed.size(); ++i) {
      if (!fs::exists(listed_stacks[i])) continue;
      points.push_back(listed[i]);
      stacks.push_back(listed_stacks[i]);
      start_s.push_back(listed[i].at("t_s").get<double>());
    }
    if (!stacks.empty()) join_time_points(stacks, start_s, joined_path);
  }
  r.points_recovered = static_cast<int>(points.size());
  std::string point_stacks = "kept";
  if (!stacks.empty()) {
    r.stack_path = joined_path;
    // As the series would have: the point stacks go once the joined one holds them.
    const std::optional<JoinedStack> whole = complete_joined_stack(joined_path);
    if (whole && whole->points == r.points_recovered) {
      remove_point_stacks(stacks);
      point_stacks = "removed";
    }
  }
  r.csv_path = points_dir.parent_path() / (name + ".tracks.csv");
  write_tracks_csv(r.csv_path, points);
  report["points"] = points;
  report["tracks"] = tracks_by_id(points);
  report["scan"]["state"] = "interrupted";
  report["scan"]["points_done"] = r.points_recovered;
  report["scan"]["point_stacks"] = point_stacks;
  report["scan"]["stack_file"] =
      r.stack_path.empty() ? json() : json(r.stack_path.filename().string());
  report["recovery"] = {{"points_recovered", r.points_recovered},
                        {"in_flight_point_recovered", r.in_flight_recovered}};
  write_file_durably(r.report_path, report.dump(2) + "\n");
  r.report = report;
  return r;
}

}  // namespace pinhole::acquisition
