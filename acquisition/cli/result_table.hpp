#pragma once
// The human-readable summary of a report: per object, measured volume and area
// beside the ground truth and the error in %, when the report has truth.

#include <cstdio>

#include <nlohmann/json.hpp>

namespace pinhole::cli {

void print_result_table(std::FILE* out, const nlohmann::json& report);

}  // namespace pinhole::cli
