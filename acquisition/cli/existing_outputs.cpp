#include "existing_outputs.hpp"

#include "bad_input.hpp"

namespace pinhole::cli {

void refuse_existing_outputs(const std::vector<std::filesystem::path>& files, bool force,
                             const std::string& option) {
  if (force) return;
  for (const std::filesystem::path& f : files) {
    std::error_code ec;
    if (std::filesystem::exists(f, ec)) {
      throw BadInput(f.string() +
                     " exists (from an earlier run?): --force writes over it, or give another " +
                     option);
    }
  }
}

void add_force_flag(CLI::App& command, bool& force, const std::string& what) {
  command.add_flag("--force", force, "write over " + what + " an earlier run left there");
}

}  // namespace pinhole::cli
