#pragma once
// `pinhole recover` and the daemon's start: a scan whose process died leaves
// NAME.ome.tif.partial (and the report placeholder written when it started).
// recover_scan finishes the stack (storage/stack_recovery.hpp) and writes
// NAME.report.json marked "interrupted", saying which planes exist.

#include <filesystem>

#include <nlohmann/json.hpp>

#include "pinhole/acquisition/storage/stack_recovery.hpp"

namespace pinhole::acquisition {

struct RecoveredScan {
  RecoveredStack stack;
  std::filesystem::path report_path;
  nlohmann::json report;
};

// TiffError / std::invalid_argument as recover_partial_stack.
RecoveredScan recover_scan(const std::filesystem::path& partial);

// Every NAME.ome.tif.partial directly in `dir`, oldest first.
std::vector<std::filesystem::path> partial_stacks_in(const std::filesystem::path& dir);

}  // namespace pinhole::acquisition
