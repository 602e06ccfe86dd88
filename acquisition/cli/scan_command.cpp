// `pinhole scan PLAN.yaml [--out DIR]`: runs a plan, writes NAME.ome.tif and
// NAME.report.json, and prints the measurements (with ground truth on the simulator).
#include <unistd.h>

#include <cstdio>
#include <csignal>

#include "commands.hpp"
#include "dry_run.hpp"
#include "progress_printer.hpp"
#include "result_table.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/storage/free_space.hpp"
#include "pinhole/drivers/device_error.hpp"

namespace pinhole::cli {

namespace {
acquisition::ScanControl* g_control = nullptr;
// Ctrl-C and SIGTERM cancel at the next slice boundary, so the stack and report stay valid.
void on_interrupt(int) {
  if (g_control) g_control->cancel = true;
}
}  // namespace

CLI::App* add_scan_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("scan", "run a scan plan and measure it live");
  struct Args {
    std::string plan;
    std::string out = "out";
    bool quiet = false;
    bool dry_run = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PLAN", args->plan, "scan plan (config/scans/*.yaml)")->required();
  cmd->add_option("--out", args->out, "output folder for the stack and report")->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "no progress output");
  cmd->add_flag("--dry-run", args->dry_run,
                "print the schedule (every move and exposure), duration and data size; touch no hardware");
  cmd->callback([&action, args] {
    action = [args] {
      acquisition::ScanPlan plan;
      acquisition::Instrument instrument;
      try {
        plan = acquisition::load_plan(args->plan);
        if (args->dry_run) {
          print_dry_run(stdout, plan);
          return kExitOk;
        }
        instrument = acquisition::open_instrument_for(plan, acquisition::default_registry());
      } catch (const drivers::ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return kExitBadInput;
      }
      ProgressPrinter printer(isatty(STDERR_FILENO));
      acquisition::ScanOptions options;
      options.out_dir = args->out;
      if (!args->quiet) options.on_progress = [&](const acquisition::ScanProgress& p) { printer.update(p); };
      options.on_measurement = [&](const std::string& channel, bool coarse,
                                   const processing::MeasurementResult& r) {
        if (args->quiet) return;
        for (const auto& o : r.objects) {
          std::fprintf(stderr, "%s%s %s object %d: volume %.2f um3, area %.2f um2\n",
                       isatty(STDERR_FILENO) ? "\n" : "", coarse ? "coarse (pass 1)" : "final",
                       channel.c_str(), o.id, o.volume_um3, o.area_um2);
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
      std::printf("scan %s: %s, %d of %d frames", plan.name.c_str(),
                  scan["state"].get<std::string>().c_str(), result.outcome.frames_published,
                  result.outcome.frames_planned);
      if (!result.outcome.reason.empty()) std::printf(" (%s)", result.outcome.reason.c_str());
      std::printf("\nstack  %s\nreport %s\n", result.stack_path.c_str(), result.report_path.c_str());
      print_result_table(stdout, result.report);
      return result.outcome.state == acquisition::ScanState::Completed ? kExitOk : kExitFailed;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
