#include "time_lapse_scan.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "commands.hpp"
#include "pinhole/acquisition/engine/time_lapse_runner.hpp"
#include "pinhole/acquisition/report/time_lapse_report.hpp"

namespace pinhole::cli {

int run_time_lapse_scan(const acquisition::ScanPlan& plan, acquisition::Instrument& instrument,
                        const acquisition::ScanOptions& options, acquisition::ScanControl& control,
                        bool quiet, bool keep_point_stacks) {
  acquisition::TimeLapseOptions series;
  series.keep_point_stacks = keep_point_stacks;
  series.scan = options;
  series.scan.on_progress = nullptr;  // one line per point instead of a bar per stack
  series.scan.on_measurement = nullptr;
  series.on_time_point = [&](const nlohmann::json& point) {
    if (quiet) return;
    std::string volumes;
    for (const auto& t : point.at("tracks")) {
      if (t.contains("volume_um3")) {
        volumes +=
            fmt::format(" {}:{:.1f}", t.at("track").get<int>(), t.at("volume_um3").get<double>());
      }
    }
    std::printf("point %d of %d at %.1f s: %s,%s um3\n", point.at("point").get<int>(),
                plan.time->points, point.at("t_s").get<double>(),
                point.at("state").get<std::string>().c_str(), volumes.c_str());
    std::fflush(stdout);
  };
  const acquisition::TimeLapseResult result =
      acquisition::run_time_lapse(plan, instrument, series, control);
  std::printf("time-lapse %s: %s, %d of %d points", plan.name.c_str(),
              std::string(to_string(result.state)).c_str(), result.points_done, plan.time->points);
  if (!result.reason.empty()) std::printf(" (%s)", result.reason.c_str());
  std::printf("\n");
  if (!result.stack_path.empty()) std::printf("stack  %s\n", result.stack_path.c_str());
  std::printf("report %s\ntracks %s\npoints %s\n", result.report_path.c_str(),
              result.csv_path.c_str(), acquisition::time_points_dir(options.out_dir, plan).c_str());
  std::fputs(acquisition::tracks_table(result.report).c_str(), stdout);
  return result.state == acquisition::ScanState::Completed ? kExitOk : kExitFailed;
}

}  // namespace pinhole::cli
