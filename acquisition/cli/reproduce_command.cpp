// `pinhole reproduce --out DIR [--quick]`: the 1998 report's Tables 1-5 and
// its findings on simulated data, beside pinhole's default pipeline, with
// plots (acquisition/reproduce/).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "bad_input.hpp"
#include "commands.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "reproduction.hpp"

namespace pinhole::cli {

namespace {

namespace fs = std::filesystem;

// An --out that cannot be made or written is refused before anything is simulated.
void check_out_dir(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw BadInput("--out " + dir.string() + ": not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw BadInput("--out " + dir.string() + ": cannot create it (" + ec.message() + ")");
  const fs::path probe = dir / ".pinhole-reproduce-probe";
  {
    std::ofstream out(probe);
    if (!(out << "probe\n") || !out.flush())
      throw BadInput("--out " + dir.string() + ": cannot write there");
  }
  fs::remove(probe, ec);
}

void check_config_dir(const fs::path& dir) {
  for (const char* file : {"dyes.yaml", "hardware/sim.yaml", "specimens/bead.yaml"}) {
    if (!fs::is_regular_file(dir / file)) {
      throw BadInput("--config " + dir.string() + ": no " + file +
                     " (the folder pinhole ships as config/)");
    }
  }
}

}  // namespace

CLI::App* add_reproduce_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("reproduce",
                                 "simulate the 1998 report's bead data sets, measure them its way "
                                 "and pinhole's, and write its Tables 1-5 "
                                 "beside pinhole's numbers, CSVs and plots into DIR");
  auto options = std::make_shared<reproduce::ReproduceOptions>();
  options->config = PINHOLE_CONFIG_DIR;
  cmd->add_option("--out", options->out,
                  "folder for report.md, the CSVs, the plots, the stacks and their inputs")
      ->required();
  cmd->add_flag(
      "--quick", options->quick,
      "a reduced run (ROIs round the bead, fewer voxel sizes, orientations and levels): seconds");
  cmd->add_option("--config", options->config,
                  "the config/ folder the simulator reads (dyes, hardware, specimens)")
      ->capture_default_str();
  cmd->add_option("--threads", options->threads,
                  "threads for the marching cubes (the numbers do not depend on it)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->callback([&action, options] {
    action = [options] {
      try {
        check_out_dir(options->out);
        check_config_dir(options->config);
        const bool all_hold = reproduce::run_reproduction(*options, stdout);
        return all_hold ? kExitOk : kExitFailed;
      } catch (const BadInput& e) {
        std::fprintf(stderr, "pinhole reproduce: %s\n", e.what());
        return kExitBadInput;
      } catch (const drivers::ConfigError& e) {
        std::fprintf(stderr, "pinhole reproduce: %s\n", e.what());
        return kExitBadInput;
      }
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
