#pragma once
// The files a scan left in its folder, as its status names them.

#include <filesystem>
#include <string>

#include "pinhole/acquisition/daemon/scan_status.hpp"

namespace pinhole::acquisition::daemon {

// The first file of `dir` whose name ends in `suffix`, "" when there is none.
inline std::string first_file_ending(const std::filesystem::path& dir, const std::string& suffix) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return name;
    }
  }
  return "";
}

// The scan's folder (absolute), and the names of the stack, report and
// partial stack it left there.
inline void list_files(ScanStatus& status, const std::filesystem::path& dir) {
  std::error_code ec;
  const std::filesystem::path folder = std::filesystem::weakly_canonical(std::filesystem::absolute(dir), ec);
  status.folder = (ec ? std::filesystem::absolute(dir) : folder).string();
  status.stack_file = first_file_ending(dir, ".ome.tif");
  status.report_file = first_file_ending(dir, ".report.json");
  status.partial_stack_file = first_file_ending(dir, ".ome.tif.partial");
}

}  // namespace pinhole::acquisition::daemon
