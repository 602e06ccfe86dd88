#include "pinhole/acquisition/engine/time_lapse_runner.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>

#include "pinhole/acquisition/engine/stack_writer_sink.hpp"
#include "pinhole/acquisition/report/time_lapse_report.hpp"
#include "pinhole/acquisition/storage/durable_file.hpp"
#include "pinhole/acquisition/storage/free_space.hpp"
#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/time_series_stack.hpp"
#include "pinhole/acquisition/version.hpp"
#include "pinhole/processing/object_tracking.hpp"

namespace pinhole::acquisition {

using nlohmann::json;

std::string tracked_channel(const ScanPlan& plan) {
  if (plan.chondron) return plan.chondron->cell;
  for (const ChannelPlan& c : plan.channels) {
    if (c.measure) return c.name;
  }
  return "";
}

ScanPlan time_point_plan(const ScanPlan& plan, int index) {
  ScanPlan point = plan;
  point.time.reset();
  point.name = fmt::format("{}-t{:03d}", plan.name, index + 1);
  return point;
}

std::filesystem::path time_points_dir(const std::filesystem::path& out_dir, const ScanPlan& plan) {
  return out_dir / (plan.name + ".points");
}

std::uint64_t planned_time_lapse_bytes(const ScanPlan& plan, double pixel_um) {
  if (!plan.time) return planned_scan_bytes(plan, pixel_um);
  const ScanPlan point = time_point_plan(plan, 0);
  const std::uint64_t stack =
      estimated_file_bytes(stack_layout_of(point, pixel_um), TiffCompression::None);
  const auto points = static_cast<std::uint64_t>(plan.time->points);
  return 2 * points * stack + planned_scan_bytes(point, pixel_um);
}

namespace {

// The series' report as far as it has come; written after every point, so
// that what a crash leaves says which points are complete.
json series_report(const ScanPlan& plan, const Instrument& instrument, const std::string& channel,
                   const json& points, ScanState state, const std::string& reason, double wall_s,
                   double device_s, const std::filesystem::path& stack,
                   const std::string& point_stacks) {
  return {{"schema", "pinhole.time-lapse/1"},
          {"scan",
           {{"plan", plan.source.string()},
            {"name", plan.name},
            {"hardware", instrument.profile.string()},
            {"instrument", instrument.name},
            {"software", {{"name", "pinhole"}, {"version", kVersion}}},
            {"state", to_string(state)},
            {"reason", reason},
            {"interval_s", plan.time->interval_s},
            {"points_planned", plan.time->points},
            {"points_done", points.size()},
            {"points_dir", time_points_dir("", plan).string()},
            {"stack_file", stack.empty() ? json() : json(stack.filename().string())},
            {"point_stacks", point_stacks},
            {"timings", {{"wall_s", wall_s}, {"device_s", device_s}}}}},
          {"tracked_channel", channel},
          {"points", points},
          {"tracks", tracks_by_id(points)}};
}

}  // namespace

TimeLapseResult run_time_lapse(const ScanPlan& plan, Instrument& instrument,
                               const TimeLapseOptions& options, ScanControl& control) {
  if (!plan.time) throw std::invalid_argument("run_time_lapse: the plan has no time: section");
  const auto wall_start = std::chrono::steady_clock::now();
  TimeLapseResult result;
  const std::filesystem::path& out = options.scan.out_dir;
  std::filesystem::create_directories(time_points_dir(out, plan));
  require_free_space(out, planned_time_lapse_bytes(plan, instrument.pixel_um),
                     fmt::format("every one of the {} points' stacks and the joined stack beside "
                                 "them, and what the point in flight needs",
                                 plan.time->points));
  result.report_path = out / (plan.name + ".report.json");
  result.csv_path = out / (plan.name + ".tracks.csv");
  const std::string channel = tracked_channel(plan);
  processing::ObjectTracker tracker;
  json points = json::array();
  std::vector<std::filesystem::path> stacks;
  std::string point_stacks = "kept";
  double device_s = 0.0, first_start_s = 0.0;
  ScanState state = ScanState::Completed;
  std::string reason;
  const double first_z = plan.grid.start_um;
  for (int p = 0; p < plan.time->points; ++p) {
    if (control.cancel.load()) {
      state = ScanState::Cancelled;
      reason = fmt::format("cancelled before point {} of {}", p + 1, plan.time->points);
      break;
    }
    if (p > 0) {
      // Each stack starts interval_s after the one before it; a stack that
      // overran starts the next at once (the report says by how much).
      const double due = first_start_s + plan.time->interval_s * p;
      const double now = instrument.clock->now_s();
      if (due > now) instrument.clock->sleep_for_s(due - now);
    }
    const ScanPlan point_plan = time_point_plan(plan, p);
    ScanOptions point_options = options.scan;
    point_options.out_dir = time_points_dir(out, plan);
    // A point is awaited whole (its time_point), so no early coarse result is measured.
    point_options.coarse_results = false;
    ScanResult scan = run_scan(point_plan, instrument, point_options, control);
    if (p == 0) first_start_s = scan.outcome.started_s;
    device_s += scan.outcome.finished_s - scan.outcome.started_s;
    if (!plan.grid.relative_to_focus && p + 1 < plan.time->points) {
      // Back to the stack's start while it waits (a relative grid's engine returns to the focus).
      try {
        instrument.stage->move_to(first_z);
      } catch (const std::exception& e) {
        spdlog::warn("time-lapse {}: returning the stage to {:.3f} um: {}", plan.name, first_z,
                     e.what());
      }
    }
    const double t_s = scan.outcome.started_s - first_start_s;
    const std::vector<processing::ObjectMeasurement> objects = report_objects(scan.report, channel);
    const std::vector<processing::TrackPoint> tracks = tracker.add_time_point(objects);
    json entry = {
        {"point", p + 1},
        {"t_s", t_s},
        {"late_s", p == 0 ? 0.0 : std::max(0.0, t_s - plan.time->interval_s * p)},
        {"duration_s", scan.outcome.finished_s - scan.outcome.started_s},
        {"state", to_string(scan.outcome.state)},
        {"report", (time_points_dir("", plan) / scan.report_path.filename()).string()},
        {"iso",
         scan.report.contains("settings") ? scan.report["settings"].value("iso", json()) : json()},
        {"tracks", track_numbers(scan.report, channel, objects, tracks)}};
    points.push_back(entry);
    if (scan.outcome.state == ScanState::Completed) stacks.push_back(scan.stack_path);
    if (options.on_time_point) options.on_time_point(entry);
    const ScanState point_state = scan.outcome.state;
    const std::string point_reason = scan.outcome.reason;
    scan.report = json{
        {"scan", scan.report["scan"]}};  // the point's own file keeps it all; memory stays flat
    result.points.push_back(std::move(scan));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    write_file_durably(result.report_path,
                       series_report(plan, instrument, channel, points, ScanState::Running, "",
                                     wall, device_s, {}, "kept")
                               .dump(2) +
                           "\n");
    if (point_state != ScanState::Completed) {
      state = point_state;
      reason = fmt::format("point {}: {}", p + 1, point_reason);
      break;
    }
  }
  result.state = state;
  result.reason = reason;
  result.points_done = static_cast<int>(points.size());
  if (options.join_stacks && !stacks.empty()) {
    result.stack_path = out / (plan.name + ".ome.tif");
    std::vector<double> delta_t;
    for (const json& p : points) {
      if (p.at("state").get<std::string>() == "completed")
        delta_t.push_back(p.at("t_s").get<double>());
    }
    const JoinedStack joined = join_time_points(stacks, delta_t, result.stack_path);
    if (!options.keep_point_stacks) {
      const std::optional<JoinedStack> found = complete_joined_stack(result.stack_path);
      if (found && found->points == joined.points && found->size_z == joined.size_z &&
          found->size_c == joined.size_c) {
        remove_point_stacks(stacks);
        point_stacks = "removed";
      } else {
        spdlog::warn("time-lapse {}: {} did not read back whole; the point stacks are kept",
                     plan.name, result.stack_path.string());
      }
    }
  }
  write_tracks_csv(result.csv_path, points);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.report = series_report(plan, instrument, channel, points, state, reason, wall, device_s,
                                result.stack_path, point_stacks);
  write_file_durably(result.report_path, result.report.dump(2) + "\n");
  return result;
}

}  // namespace pinhole::acquisition
