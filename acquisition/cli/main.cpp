// pinhole: scan, measure and validate from the command line.
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "pinhole/acquisition/version.hpp"
#include "pinhole/processing/heap_policy.hpp"

int main(int argc, char** argv) {
  // Scans and measurements reuse freed slice buffers rather than fault in fresh pages.
  pinhole::processing::keep_freed_heap_for_reuse();
  // A file-size limit (RLIMIT_FSIZE) must fail the write (EFBIG, reported as a
  // full disk) rather than kill the process and lose the report.
  std::signal(SIGXFSZ, SIG_IGN);
  // Logs go to stderr so stdout carries only results (tables, JSON).
  spdlog::set_default_logger(spdlog::stderr_color_mt("pinhole"));
  spdlog::set_pattern("%^%l%$: %v");
  spdlog::set_level(spdlog::level::warn);

  CLI::App app{"pinhole: confocal z-stack acquisition with live marching-cubes measurement"};
  app.set_version_flag("--version", std::string("pinhole ") + pinhole::acquisition::kVersion);
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose,
               "log what is done to stderr (the instrument, each channel's settings, the sinks' counters); "
               "before or after the command");
  // Subcommands pass the options they do not know (-v) to the app, so -v may follow them.
  app.fallthrough();

  pinhole::cli::Action action;
  pinhole::cli::add_scan_command(app, action);
  pinhole::cli::add_measure_command(app, action);
  pinhole::cli::add_validate_command(app, action);
  pinhole::cli::add_submit_command(app, action);
  pinhole::cli::add_status_command(app, action);
  pinhole::cli::add_watch_command(app, action);
  pinhole::cli::add_cancel_command(app, action);
  pinhole::cli::add_devices_command(app, action);
  pinhole::cli::add_simulate_command(app, action);
  pinhole::cli::add_recover_command(app, action);
  pinhole::cli::add_psf_command(app, action);
  pinhole::cli::add_calibrate_command(app, action);
  pinhole::cli::add_reproduce_command(app, action);
  pinhole::cli::add_export_command(app, action);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // Named after the command it is about, with where its usage is.
    std::string command = "pinhole";
    const CLI::App* last = &app;
    for (const CLI::App* sub = &app; sub;) {
      const auto parsed = sub->get_subcommands();
      sub = parsed.empty() ? nullptr : parsed.front();
      if (sub) {
        command += " " + sub->get_name();
        last = sub;
      }
    }
    std::string what = e.what();
    if (what == "A subcommand is required") {
      what = "needs one of its commands:";
      for (const CLI::App* sub : last->get_subcommands({})) what += " " + sub->get_name();
    }
    std::fprintf(stderr, "%s: %s\nRun `%s --help` for its usage.\n", command.c_str(), what.c_str(), command.c_str());
    return pinhole::cli::kExitBadInput;
  }
  if (verbose) spdlog::set_level(spdlog::level::info);
  try {
    return action();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pinhole: %s\n", e.what());
    return pinhole::cli::kExitFailed;
  }
}
