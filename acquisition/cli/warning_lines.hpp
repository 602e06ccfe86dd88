#pragma once
// Warnings on the terminal: one marked line each ("warning: ..."), after the
// results they qualify, so a reader of the table cannot miss them.

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pinhole::cli {

void print_warnings(std::FILE* out, const std::vector<std::string>& warnings);
// The report's `warnings` array, however many there are (none: nothing printed).
void print_report_warnings(std::FILE* out, const nlohmann::json& report);

}  // namespace pinhole::cli
