// `pinhole recover FILE.ome.tif.partial`: finishes the stack of a scan whose
// process died (kill -9, crash, power loss) into FILE.ome.tif, marked
// interrupted, and writes the report beside it; also when the process died
// after FILE.ome.tif was finished (no partial left) or before its first plane.
// `pinhole recover OUT/NAME.points`: every complete point of a time-lapse
// whose process died, joined into OUT/NAME.ome.tif (time_lapse_recovery.hpp).
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "pinhole/acquisition/engine/scan_recovery.hpp"
#include "pinhole/acquisition/engine/time_lapse_recovery.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"

namespace pinhole::cli {

namespace {
int recover_time_lapse(const std::filesystem::path& points_dir) {
  acquisition::RecoveredTimeLapse r;
  try {
    r = acquisition::recover_time_lapse(points_dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pinhole recover: %s\n", e.what());
    return kExitBadInput;
  }
  std::printf("recovered %d of %d time points%s%s%s\n", r.points_recovered, r.points_planned,
              r.stack_path.empty() ? "" : " into ", r.stack_path.c_str(),
              r.in_flight_recovered ? " (the point in flight was incomplete and is left out)" : "");
  std::printf("report %s\ntracks %s\n", r.report_path.c_str(), r.csv_path.c_str());
  return kExitOk;
}
}  // namespace

CLI::App* add_recover_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "recover", "finish the partial stack of an interrupted scan into a valid OME-TIFF");
  auto file = std::make_shared<std::string>();
  cmd->add_option(
         "FILE", *file,
         "NAME.ome.tif.partial left by the interrupted scan, or a time-lapse's NAME.points")
      ->required();
  cmd->callback([&action, file] {
    action = [file] {
      if (acquisition::is_time_lapse_points_dir(*file)) return recover_time_lapse(*file);
      acquisition::RecoveredScan r;
      const bool had_partial = std::filesystem::exists(*file);
      try {
        r = acquisition::recover_scan(*file);
      } catch (const acquisition::TiffError& e) {
        std::fprintf(stderr, "pinhole recover: %s\n", e.what());
        return kExitBadInput;
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "pinhole recover: %s\n", e.what());
        return kExitBadInput;
      }
      const auto& s = r.stack;
      if (s.stack.path.empty()) {
        std::printf(
            "no plane of %s had been completely written: the scan died before its first one, so "
            "there is "
            "no stack%s\n",
            s.partial.c_str(),
            r.report.value("recovery", nlohmann::json::object()).value("partial_kept", false)
                ? ""
                : " (the empty file was removed)");
      } else if (s.was_finished && !had_partial) {
        std::printf("%s was finished before the scan died; its report was written afresh\n",
                    s.stack.path.c_str());
      } else if (s.was_finished) {
        std::printf("%s was already finished; removed the leftover %s\n", s.stack.path.c_str(),
                    s.partial.c_str());
      } else {
        std::printf("recovered %d planes into %s (%s; %zu planned planes missing)\n",
                    s.planes_recovered, s.stack.path.c_str(),
                    s.stack.complete ? "complete" : "incomplete", s.stack.missing.size());
        if (!s.stopped_because.empty()) std::printf("stopped at: %s\n", s.stopped_because.c_str());
      }
      std::printf("report %s\n", r.report_path.c_str());
      return kExitOk;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
