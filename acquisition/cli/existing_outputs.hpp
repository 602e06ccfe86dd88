#pragma once
// Files a command would write over are refused unless --force: a second run
// into the same place must not replace the first run's stack, report or mesh
// unasked.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace pinhole::cli {

// Throws BadInput for the first of `files` that exists: "PATH exists: --force
// writes over it, or give another `option`".
void refuse_existing_outputs(const std::vector<std::filesystem::path>& files, bool force,
                             const std::string& option);

void add_force_flag(CLI::App& command, bool& force, const std::string& what);

}  // namespace pinhole::cli
