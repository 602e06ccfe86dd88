// `pinhole scan PLAN.yaml [--out DIR]`: runs a plan, writes NAME.ome.tif and
// NAME.report.json, and prints the measurements (with ground truth on the simulator).
// A plan file with a `scans:` list runs each scan in turn, then prints a summary.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "bad_input.hpp"
#include "chondron_table.hpp"
#include "commands.hpp"
#include "dry_run.hpp"
#include "existing_outputs.hpp"
#include "pinhole/acquisition/config_kind.hpp"
#include "pinhole/acquisition/engine/instrument_check.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/plan/plan_series.hpp"
#include "pinhole/acquisition/storage/free_space.hpp"
#include "pinhole/drivers/device_error.hpp"
#include "progress_printer.hpp"
#include "result_table.hpp"
#include "series_summary.hpp"
#include "time_lapse_scan.hpp"
#include "warning_lines.hpp"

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
  bool force = false;
  bool keep_point_stacks = false;
};

// Every file the scans of `series` write (stack, its partial file, report), for --force.
std::vector<std::filesystem::path> outputs_of(const acquisition::PlanSeries& series,
                                              const std::string& out) {
  std::vector<std::filesystem::path> files;
  for (const auto& plan : series.scans) {
    for (const char* suffix : {".ome.tif", ".ome.tif.partial", ".report.json", ".tracks.csv"})
      files.push_back(std::filesystem::path(out) / (plan.name + suffix));
  }
  return files;
}

// -v: what the scan runs on and with, and what its sinks did.
void log_instrument_and_channels(const acquisition::Instrument& instrument,
                                 const acquisition::ScanPlan& plan) {
  spdlog::info("instrument {} ({}): stage {} ({}), detector {} ({}), light path {} ({})",
               instrument.name, instrument.profile.string(), instrument.stage->name(),
               instrument.stage->driver(), instrument.detector->name(),
               instrument.detector->driver(), instrument.light_path->name(),
               instrument.light_path->driver());
  spdlog::info("plan {}: {} slices from z {} um, step {} um, {} pass(es), {} frames", plan.name,
               plan.grid.slices, plan.grid.start_um, plan.grid.step_um, plan.passes.count,
               acquisition::Engine::frames_planned(plan));
  for (const auto& c : plan.channels) {
    spdlog::info(
        "channel {}: {}, laser {} nm at {} %, emission {}-{} nm, gain {}, offset {}, {}{}", c.name,
        c.dye.name, c.light.laser_line_nm, c.light.laser_power_pct, c.light.emission_min_nm,
        c.light.emission_max_nm, c.detector.gain, c.detector.offset,
        c.detector.pixel_dwell_us > 0 ? fmt::format("dwell {} us", c.detector.pixel_dwell_us)
                                      : fmt::format("exposure {} us", c.detector.exposure_us),
        c.measure ? ", measured live" : "");
  }
}

void log_counters(const nlohmann::json& report) {
  const nlohmann::json scan = report.value("scan", nlohmann::json::object());
  for (const auto& c : scan.value("counters", nlohmann::json::array())) {
    spdlog::info("sink {}: received {}, processed {}, dropped {}, waits {}, queue high water {}{}",
                 c.value("sink", ""), c.value("received", 0), c.value("processed", 0),
                 c.value("dropped", 0), c.value("waits", 0), c.value("queue_high_water", 0),
                 c.value("error", "").empty() ? "" : ", error: " + c.value("error", ""));
  }
  const nlohmann::json timings = scan.value("timings", nlohmann::json::object());
  spdlog::info("wall time {:.2f} s, instrument time {:.2f} s", timings.value("wall_s", 0.0),
               scan.value("duration_s", 0.0));
}

// The stack the scan left: the finished file, the partial one a failed finish
// left (pinhole recover completes it), or none.
void print_stack_line(const acquisition::ScanResult& result) {
  // The file the planes are in, as the report names it: the stack, or the
  // partial file when finishing it failed (recover finishes it).
  const std::string named =
      result.report.contains("scan") ? result.report["scan"].value("stack_file", "") : "";
  const std::filesystem::path file =
      named.empty() ? result.stack_path : result.stack_path.parent_path() / named;
  const std::filesystem::path partial = result.stack_path.string() + ".partial";
  if (std::filesystem::exists(file) && file.extension() == ".partial") {
    std::printf("stack  %s\nthe stack was not finished; when there is room: pinhole recover %s\n",
                file.c_str(), file.c_str());
  } else if (std::filesystem::exists(file)) {
    std::printf("stack  %s\n", file.c_str());
  } else if (std::filesystem::exists(partial)) {
    std::printf("stack  %s\nthe stack was not finished: pinhole recover %s completes it\n",
                partial.c_str(), partial.c_str());
  } else {
    std::printf("stack  none: no stack written\n");
  }
}

// One scan, start to summary; kExitBadInput when it was refused before anything moved.
int run_one(const acquisition::ScanPlan& plan, const Args& args, SeriesEntry& entry) {
  acquisition::Instrument instrument;
  acquisition::ScanOptions options;
  try {
    instrument = acquisition::open_instrument_for(plan, acquisition::default_registry());
    // What `pinhole validate` checked, now against the devices opened.
    options.plan_warnings =
        acquisition::check_plan_on_instrument(plan, acquisition::traits_of(instrument));
  } catch (const drivers::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  }
  log_instrument_and_channels(instrument, plan);
  ProgressPrinter printer(isatty(STDERR_FILENO));
  options.out_dir = args.out;
  if (!args.quiet)
    options.on_progress = [&](const acquisition::ScanProgress& p) { printer.update(p); };
  // The progress's live volume follows the first measured channel; its final result ends it.
  const auto first_measured =
      std::find_if(plan.channels.begin(), plan.channels.end(),
                   [](const acquisition::ChannelPlan& c) { return c.measure; });
  options.on_measurement = [&](const std::string& channel, bool coarse,
                               const processing::MeasurementResult& r) {
    if (args.quiet) return;
    double largest = 0;
    for (const auto& o : r.objects) {
      printer.note(fmt::format("{} {} object {}: volume {:.2f} um3, area {:.2f} um2",
                               coarse ? "coarse (pass 1)" : "final", channel, o.id, o.volume_um3,
                               o.area_um2));
      largest = std::max(largest, o.enclosed_volume_um3);
    }
    if (!coarse && first_measured != plan.channels.end() && channel == first_measured->name) {
      printer.final_volume(largest);
    }
  };
  acquisition::ScanControl control;
  g_control = &control;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  acquisition::ScanResult result;
  try {
    if (plan.time) {
      const int code = run_time_lapse_scan(plan, instrument, options, control, args.quiet,
                                           args.keep_point_stacks);
      std::signal(SIGINT, SIG_DFL);
      std::signal(SIGTERM, SIG_DFL);
      g_control = nullptr;
      entry.state = code == kExitOk ? "completed" : "failed";
      return code;
    }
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

  log_counters(result.report);
  const auto& scan = result.report["scan"];
  entry.state = scan["state"].get<std::string>();
  entry.report = result.report;
  std::printf("scan %s: %s, %d of %d frames", plan.name.c_str(), entry.state.c_str(),
              result.outcome.frames_published, result.outcome.frames_planned);
  if (!result.outcome.reason.empty()) std::printf(" (%s)", result.outcome.reason.c_str());
  std::printf("\n");
  print_stack_line(result);
  std::printf("report %s\n", result.report_path.c_str());
  if (result.report.contains("meshes")) {
    for (const auto& [channel, files] : result.report["meshes"].items()) {
      for (const auto& f : files)
        std::printf(
            "mesh   %s\n",
            (std::filesystem::path(args.out) / f.at("file").get<std::string>()).string().c_str());
    }
  }
  print_result_table(stdout, result.report);
  print_chondron_table(stdout, result.report);
  print_report_warnings(stdout, result.report);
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
  auto* cmd = app.add_subcommand(
      "scan", "run a scan plan (or a plan file's list of scans) and measure it live");
  auto args = std::make_shared<Args>();
  cmd->add_option("PLAN", args->plan, "scan plan (config/scans/*.yaml)")->required();
  cmd->add_option("--out", args->out, "output folder for the stack and report")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "no progress output");
  add_force_flag(*cmd, args->force, "the stacks and reports");
  cmd->add_flag("--keep-point-stacks", args->keep_point_stacks,
                "a time-lapse keeps each point's stack beside the joined one (twice the pixels)");
  cmd->add_flag(
      "--dry-run", args->dry_run,
      "print the schedule (every move and exposure), duration and data size; touch no hardware");
  cmd->callback([&action, args] {
    action = [args] {
      acquisition::PlanSeries series;
      try {
        series = acquisition::load_plan_series(args->plan);
        // Every entry checked as `pinhole validate` checks it (hardware profiles, an
        // unreadable one named at the entry's `hardware`, and the instrument each
        // runs on) before the dry run prints or the first scan moves anything.
        std::vector<std::string> warnings;
        acquisition::validate_config_file(args->plan, &warnings);
        if (args->dry_run) {
          print_dry_run(stdout, series);
          print_warnings(stdout, warnings);
          return kExitOk;
        }
        refuse_existing_outputs(outputs_of(series, args->out), args->force, "--out folder");
      } catch (const drivers::ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return kExitBadInput;
      } catch (const BadInput& e) {
        std::fprintf(stderr, "pinhole scan: %s\n", e.what());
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
