#pragma once
// A chondron plan's results on the terminal: per chondron the cell, total and
// pericellular volume (beside the truth and the error in %, when the report
// has truth), then every object that could not be paired and why.

#include <cstdio>
#include <nlohmann/json.hpp>

namespace pinhole::cli {

// Prints nothing for a report without a `chondron` section.
void print_chondron_table(std::FILE* out, const nlohmann::json& report);

}  // namespace pinhole::cli
