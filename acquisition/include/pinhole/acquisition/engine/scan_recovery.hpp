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

// Also when the process died at the very start or the very end: with no
// partial left but NAME.ome.tif finished beside a report still saying
// "running" (killed after the final rename, before the report), the report is
// made true to the stack; with a report saying "running" and a partial holding
// no complete plane (killed before the first plane reached the disk), the
// report says there is no stack (stack.path empty) and a partial holding only
// its TIFF header is removed. TiffError / std::invalid_argument as
// recover_partial_stack otherwise.
RecoveredScan recover_scan(const std::filesystem::path& partial);

// Every NAME.ome.tif.partial directly in `dir`, oldest first.
std::vector<std::filesystem::path> partial_stacks_in(const std::filesystem::path& dir);

// What recover_scan should be given for every scan in `dir` that did not end:
// each partial, and NAME.ome.tif.partial (which need not exist) for each
// NAME.report.json still saying "running".
std::vector<std::filesystem::path> unfinished_scans_in(const std::filesystem::path& dir);

}  // namespace pinhole::acquisition
