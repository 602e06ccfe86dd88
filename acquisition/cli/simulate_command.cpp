// `pinhole simulate SPECIMEN.yaml --plan PLAN.yaml --out STACK.ome.tif`: renders a
// specimen on the simulated confocal of the plan's hardware profile and writes
// the stack, its report and its ground truth, without a daemon.
#include <cstdio>
#include <fstream>

#include "bad_input.hpp"
#include "commands.hpp"
#include "existing_outputs.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/drivers/config_node.hpp"

namespace pinhole::cli {

namespace {

struct SimulateArgs {
  std::string specimen;
  std::string plan;
  std::string out;
  bool force = false;
};

// "dir/name.ome.tif" -> name (the plan name the runner gives its files).
std::string stack_name(const std::filesystem::path& out) {
  std::string name = out.filename().string();
  for (const char* suffix : {".ome.tiff", ".ome.tif", ".tiff", ".tif"}) {
    const std::string s(suffix);
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
      return name.substr(0, name.size() - s.size());
    }
  }
  return name;
}

int simulate(const SimulateArgs& args) {
  acquisition::ScanPlan plan = acquisition::load_plan(args.plan);
  const std::filesystem::path out(args.out);
  plan.name = stack_name(out);
  if (plan.name.empty() || plan.name[0] == '.') {
    std::fprintf(stderr, "pinhole simulate: --out %s: needs a file name such as stack.ome.tif\n", args.out.c_str());
    return kExitBadInput;
  }
  plan.simulated_specimen = std::filesystem::absolute(args.specimen);
  if (!std::filesystem::exists(*plan.simulated_specimen)) {
    std::fprintf(stderr, "pinhole simulate: %s: no such specimen file\n", args.specimen.c_str());
    return kExitBadInput;
  }
  try {
    const std::filesystem::path dir = out.parent_path();
    refuse_existing_outputs({out, dir / (plan.name + ".report.json"), dir / (plan.name + ".truth.json")}, args.force,
                            "--out");
  } catch (const BadInput& e) {
    std::fprintf(stderr, "pinhole simulate: %s\n", e.what());
    return kExitBadInput;
  }
  acquisition::Instrument instrument = acquisition::open_instrument_for(plan, acquisition::default_registry());

  acquisition::ScanOptions options;
  options.out_dir = out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
  acquisition::ScanControl control;
  const acquisition::ScanResult result = acquisition::run_scan(plan, instrument, options, control);

  const auto truth_path = options.out_dir / (plan.name + ".truth.json");
  std::ofstream(truth_path) << result.report.value("truth", nlohmann::json::array()).dump(2) << "\n";
  std::printf("stack  %s\nreport %s\ntruth  %s\n", result.stack_path.c_str(), result.report_path.c_str(),
              truth_path.c_str());
  for (const auto& t : result.report.value("truth", nlohmann::json::array())) {
    std::printf("  %-12s %-10s %-10s volume %10.3f um3  area %10.3f um2\n",
                t["object"].get<std::string>().c_str(), t["compartment"].get<std::string>().c_str(),
                t["dye"].get<std::string>().c_str(), t["volume_um3"].get<double>(), t["area_um2"].get<double>());
  }
  return result.outcome.state == acquisition::ScanState::Completed ? kExitOk : kExitFailed;
}

}  // namespace

CLI::App* add_simulate_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("simulate", "render a specimen on the simulator into a stack with ground truth");
  auto args = std::make_shared<SimulateArgs>();
  cmd->add_option("SPECIMEN", args->specimen, "specimen file (config/specimens/*.yaml)")->required();
  cmd->add_option("--plan", args->plan, "scan plan on a simulated hardware profile (z range, channels)")->required();
  cmd->add_option("--out", args->out, "output stack, e.g. out/bead.ome.tif (report and truth beside it)")->required();
  add_force_flag(*cmd, args->force, "the stack, report and truth");
  cmd->callback([&action, args] {
    action = [args] {
      try {
        return simulate(*args);
      } catch (const drivers::ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return kExitBadInput;
      }
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
