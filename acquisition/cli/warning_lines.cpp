#include "warning_lines.hpp"

namespace pinhole::cli {

void print_warnings(std::FILE* out, const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::fprintf(out, "warning: %s\n", w.c_str());
}

void print_report_warnings(std::FILE* out, const nlohmann::json& report) {
  if (!report.contains("warnings") || !report["warnings"].is_array()) return;
  for (const auto& w : report["warnings"]) {
    if (w.is_string()) std::fprintf(out, "warning: %s\n", w.get<std::string>().c_str());
  }
}

}  // namespace pinhole::cli
