// `pinhole validate FILE.yaml`: checks a plan, hardware profile, dye library or
// specimen without touching hardware.
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "warning_lines.hpp"
#include "pinhole/acquisition/config_kind.hpp"
#include "pinhole/drivers/config_node.hpp"

namespace pinhole::cli {

CLI::App* add_validate_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("validate", "check a YAML config file without touching hardware");
  auto file = std::make_shared<std::string>();
  cmd->add_option("FILE", *file, "scan plan, hardware profile, dye library or specimen")->required();
  cmd->callback([&action, file] {
    action = [file] {
      try {
        std::vector<std::string> warnings;
        const acquisition::ConfigKind kind = acquisition::validate_config_file(*file, &warnings);
        std::printf("%s: valid %s\n", file->c_str(), std::string(acquisition::to_string(kind)).c_str());
        print_warnings(stdout, warnings);
        return kExitOk;
      } catch (const drivers::ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return kExitBadInput;
      }
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
