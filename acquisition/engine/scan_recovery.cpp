#include "pinhole/acquisition/engine/scan_recovery.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "pinhole/acquisition/storage/durable_file.hpp"

namespace pinhole::acquisition {

namespace fs = std::filesystem;

namespace {

nlohmann::json planes_json(const std::vector<PlaneIndex>& planes) {
  nlohmann::json out = nlohmann::json::array();
  for (const PlaneIndex& p : planes) out.push_back({{"z", p.z}, {"c", p.c}});
  return out;
}

// The report the scan left: its placeholder ("running") or a final one; null if none parses.
nlohmann::json existing_report(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  std::stringstream text;
  text << in.rdbuf();
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception&) {
    return nullptr;  // torn by the crash; rebuilt below from the stack
  }
}

}  // namespace

std::vector<fs::path> partial_stacks_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.ends_with(".ome.tif.partial")) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

RecoveredScan recover_scan(const fs::path& partial) {
  RecoveredScan out;
  out.stack = recover_partial_stack(partial);
  const fs::path stack = final_stack_path(partial);
  std::string base = stack.filename().string();
  if (base.ends_with(".ome.tif")) base.resize(base.size() - 8);
  out.report_path = stack.parent_path() / (base + ".report.json");

  nlohmann::json report = existing_report(out.report_path);
  if (!report.is_object()) report = nlohmann::json::object();
  nlohmann::json& scan = report["scan"];
  if (!scan.is_object()) scan = {{"name", base}};
  const std::string before = scan.value("state", "");
  if (out.stack.was_finished && before == "completed") {
    out.report = report;  // nothing was lost; the report already says so
    return out;
  }
  const ClosedStack& c = out.stack.stack;
  scan["state"] = "interrupted";
  scan["reason"] = before == "running" || before.empty()
                       ? "the process writing this scan died (crash, kill -9 or power loss); the stack was recovered"
                       : scan.value("reason", "");
  scan["planes_written"] = out.stack.planes_recovered;
  report["recovery"] = {{"partial", partial.filename().string()},
                        {"stack", stack.filename().string()},
                        {"planes_recovered", out.stack.planes_recovered},
                        {"stopped_because", out.stack.stopped_because},
                        {"was_finished", out.stack.was_finished},
                        {"complete", c.complete},
                        {"stack_bigtiff", c.bigtiff},
                        {"in_stack", planes_json(c.in_stack)},
                        {"set_aside", planes_json(c.set_aside)},
                        {"missing", planes_json(c.missing)},
                        {"note", "measurements are not in this report: run pinhole measure on the recovered stack"}};
  write_file_durably(out.report_path, report.dump(2) + "\n");
  spdlog::warn("recovered {} planes of {} into {}", out.stack.planes_recovered, partial.string(), stack.string());
  out.report = std::move(report);
  return out;
}

}  // namespace pinhole::acquisition
