#pragma once
// The `pinhole` subcommands. Each adds itself to the CLI11 app and returns the
// flag that tells main() it was chosen, with the action to run.

#include <functional>

#include <CLI/CLI.hpp>

namespace pinhole::cli {

// Exit codes shared by all commands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;     // the work ran and failed (device error, failed scan)
inline constexpr int kExitBadInput = 2;   // the input was refused (bad config, bad stack, usage)

using Action = std::function<int()>;

CLI::App* add_scan_command(CLI::App& app, Action& action);
CLI::App* add_measure_command(CLI::App& app, Action& action);
CLI::App* add_validate_command(CLI::App& app, Action& action);
// Clients of the daemon (pinholed): client_*.cpp.
CLI::App* add_submit_command(CLI::App& app, Action& action);
CLI::App* add_status_command(CLI::App& app, Action& action);
CLI::App* add_watch_command(CLI::App& app, Action& action);
CLI::App* add_cancel_command(CLI::App& app, Action& action);
CLI::App* add_devices_command(CLI::App& app, Action& action);
CLI::App* add_simulate_command(CLI::App& app, Action& action);
CLI::App* add_recover_command(CLI::App& app, Action& action);
CLI::App* add_psf_command(CLI::App& app, Action& action);
CLI::App* add_calibrate_command(CLI::App& app, Action& action);
CLI::App* add_reproduce_command(CLI::App& app, Action& action);
CLI::App* add_export_command(CLI::App& app, Action& action);

}  // namespace pinhole::cli
