#pragma once
// The rows of `pinhole measure`'s batch table: one per object per stack (a
// stack without objects: one row with the object's columns empty), with the
// file, the channel and the settings, as CSV or JSON lines. Numbers are
// written to the last bit (shortest round-trip form), as in the JSON report.

#include <nlohmann/json.hpp>
#include <string>

namespace pinhole::cli {

std::string csv_header();
// The rows of one stack's report (measure_stack()'s MeasuredStack::report).
std::string csv_rows(const std::string& file, const std::string& channel,
                     const nlohmann::json& report);
std::string jsonl_rows(const std::string& file, const std::string& channel,
                       const nlohmann::json& report);

}  // namespace pinhole::cli
