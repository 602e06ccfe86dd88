// `pinhole scan PLAN.yaml [--out DIR]`: runs a plan, writes NAME.ome.tif and
// NAME.report.json, and prints the measurements (with ground truth on the simulator).
// A plan file with a `scans:` list runs each scan in turn, then prints a summary.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "dry_run.hpp"
#include "progress_printer.hpp"
#include "result_table.hpp"
#include "series_summary.hpp"
#include "pinhole/acquisition/config_kind.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/plan/plan_series.hpp"
#include "pinhole/acquisition/storage/free_space.hpp"
#include "pinhole/drivers/device_error.hpp"

namespace pinhole::cli {

namespace {
acquisition::ScanControl* g_control = nullptr;
// Ctrl-C and SIGTERM cancel at the next slice boundary, so the stack and report stay valid.
void on_interrupt(int) {
  if (g_control) g_control->cancel = true;
}

struct Args {
  std::string plan;
  std::string out = "out";
  bool quiet = false;
  bool dry_run = false;
};

// One scan, start to summary; kExitBadInput when it was refused before anything moved.
int run_one(const acquisition::ScanPlan& plan, const Args& args, SeriesEntry& entry) {
  acquisition::Instrument instrument;
  try {
    instrument = acquisition::open_instrument_for(plan, acquisition::default_registry());
  } catch (const drivers::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  }
  ProgressPrinter printer(isatty(STDERR_FILENO));
  acquisition::ScanOptions options;
  options.out_dir = args.out;
  if (!args.quiet) options.on_progress = [&](const acquisition::ScanProgress& p) { printer.update(p); };
  options.on_measurement = [&](const std::string& channel, bool coarse, const processing::MeasurementResult& r) {
    if (args.quiet) return;
    for (const auto& o : r.objects) {
      std::fprintf(stderr, "%s%s %s object %d: volume %.2f um3, area %.2f um2\n", isatty(STDERR_FILENO) ? "\n" : "",
                   coarse ? "coarse (pass 1)" : "final", channel.c_str(), o.id, o.volume_um3, o.area_um2);
    }
  };
  acquisition::ScanControl control;
  g_control = &control;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  acquisition::ScanResult result;
  try {
    result = acquisition::run_scan(plan, instrument, options, control);
  } catch (const acquisition::InsufficientSpace& e) {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    g_control = nullptr;
    std::fprintf(stderr, "pinhole scan: %s\n", e.what());
    return kExitBadInput;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  g_control = nullptr;
  printer.done();

  const auto& scan = result.report["scan"];
  entry.state = scan["state"].get<std::string>();
  entry.report = result.report;
  std::printf("scan %s: %s, %d of %d frames", plan.name.c_str(), entry.state.c_str(),
              result.outcome.frames_published, result.outcome.frames_planned);
  if (!result.outcome.reason.empty()) std::printf(" (%s)", result.outcome.reason.c_str());
  std::printf("\nstack  %s\nreport %s\n", result.stack_path.c_str(), result.report_path.c_str());
  if (result.report.contains("meshes")) {
    for (const auto& [channel, files] : result.report["meshes"].items()) {
      for (const auto& f : files)
        std::printf("mesh   %s\n", (std::filesystem::path(args.out) / f.at("file").get<std::string>()).string().c_str());
    }
  }
  print_result_table(stdout, result.report);
  return result.outcome.state == acquisition::ScanState::Completed ? kExitOk : kExitFailed;
}

// Each scan of the list in turn, each with its own stack and report; a refused
// or cancelled scan stops the series, a failed one does not.
int run_series(const acquisition::PlanSeries& series, const Args& args) {
  std::vector<SeriesEntry> entries;
  for (const auto& plan : series.scans) entries.push_back({plan.name, "not run", nullptr});
  int exit_code = kExitOk;
  for (std::size_t i = 0; i < series.scans.size(); ++i) {
    std::printf("%s== scan %zu of %zu: %s\n", i ? "\n" : "", i + 1, series.scans.size(),
                series.scans[i].name.c_str());
    std::fflush(stdout);
    const int code = run_one(series.scans[i], args, entries[i]);
    if (code == kExitBadInput) {
      exit_code = kExitBadInput;
      break;
    }
    if (code != kExitOk) exit_code = kExitFailed;
    if (entries[i].state == "cancelled") break;
  }
  print_series_summary(stdout, series.name, entries);
  return exit_code;
}
}  // namespace

CLI::App* add_scan_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("scan", "run a scan plan (or a plan file's list of scans) and measure it live");
  auto args = std::make_shared<Args>();
  cmd->add_option("PLAN", args->plan, "scan plan (config/scans/*.yaml)")->required();
  cmd->add_option("--out", args->out, "output folder for the stack and report")->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "no progress output");
  cmd->add_flag("--dry-run", args->dry_run,
                "print the schedule (every move and exposure), duration and data size; touch no hardware");
  cmd->callback([&action, args] {
    action = [args] {
      acquisition::PlanSeries series;
      try {
        series = acquisition::load_plan_series(args->plan);
        if (args->dry_run) {
          print_dry_run(stdout, series);
          return kExitOk;
        }
        // Every entry's hardware profile is checked (as `pinhole validate` does, an unreadable
        // one named at the entry's `hardware`) before the first scan moves anything.
        if (series.is_list) acquisition::validate_config_file(args->plan);
      } catch (const drivers::ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return kExitBadInput;
      }
      if (series.is_list) return run_series(series, *args);
      SeriesEntry entry;
      return run_one(series.scans.front(), *args, entry);
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
