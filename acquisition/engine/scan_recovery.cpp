#include "pinhole/acquisition/engine/scan_recovery.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "pinhole/acquisition/storage/durable_file.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"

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

namespace {

// NAME for NAME.ome.tif.
std::string scan_name_of(const fs::path& stack) {
  std::string base = stack.filename().string();
  if (base.ends_with(".ome.tif")) base.resize(base.size() - 8);
  return base;
}

bool says_running(const nlohmann::json& report) {
  return report.is_object() && report.contains("scan") && report["scan"].is_object() &&
         report["scan"].value("state", "") == "running";
}

// The stack the scan finished before it died (after the final rename, before
// its report): read whole, as the recovery of its partial would have found it.
RecoveredStack finished_stack(const fs::path& partial, const fs::path& stack) {
  const StackReader reader(stack);  // TiffError if it is not a readable stack
  RecoveredStack out;
  out.partial = partial;
  out.was_finished = true;
  out.stack.path = stack;
  out.stack.complete = !reader.info().marked_incomplete;
  out.planes_recovered = reader.info().size_z * reader.info().size_c;
  return out;
}

// The report of a scan that died before any plane was completely written.
RecoveredScan nothing_written(const fs::path& partial, const NoCompletePlane& e, RecoveredScan out,
                              nlohmann::json report) {
  std::error_code ec;
  if (e.header_only()) fs::remove(partial, ec);  // a TIFF header and nothing after it: nothing to keep
  nlohmann::json& scan = report["scan"];
  scan["state"] = "interrupted";
  scan["reason"] = "the process writing this scan died before its first plane was completely written; there is no stack";
  scan["planes_written"] = 0;
  report["recovery"] = {{"partial", partial.filename().string()},
                        {"stack", nullptr},
                        {"planes_recovered", 0},
                        {"stopped_because", e.problem()},
                        {"was_finished", false},
                        {"complete", false},
                        {"partial_kept", !e.header_only()}};
  write_file_durably(out.report_path, report.dump(2) + "\n");
  spdlog::warn("{}: no plane was completely written ({}); its report now says interrupted", partial.string(),
               e.problem());
  out.stack.partial = partial;
  out.report = std::move(report);
  return out;
}

}  // namespace

std::vector<fs::path> unfinished_scans_in(const fs::path& dir) {
  std::vector<fs::path> out = partial_stacks_in(dir);
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!name.ends_with(".report.json") || !says_running(existing_report(entry.path()))) continue;
    fs::path partial = dir / (name.substr(0, name.size() - 12) + ".ome.tif.partial");
    if (std::find(out.begin(), out.end(), partial) == out.end()) out.push_back(std::move(partial));
  }
  std::sort(out.begin(), out.end());
  return out;
}

RecoveredScan recover_scan(const fs::path& partial) {
  RecoveredScan out;
  const fs::path stack = final_stack_path(partial);
  const std::string base = scan_name_of(stack);
  out.report_path = stack.parent_path() / (base + ".report.json");
  nlohmann::json report = existing_report(out.report_path);
  const bool died_running = says_running(report);
  if (!report.is_object()) report = nlohmann::json::object();
  if (!report["scan"].is_object()) report["scan"] = {{"name", base}};
  if (!fs::exists(partial) && fs::exists(stack)) {
    out.stack = finished_stack(partial, stack);  // died after the final rename, before the report
  } else if (!fs::exists(partial) && died_running) {
    // Died after the report's placeholder, before the partial file was made.
    return nothing_written(partial, NoCompletePlane(partial, "the scan died before its partial file was made", true),
                           std::move(out), std::move(report));
  } else {
    try {
      out.stack = recover_partial_stack(partial);
    } catch (const NoCompletePlane& e) {
      if (!died_running) throw;  // no report says a scan was writing it: it may be any file
      return nothing_written(partial, e, std::move(out), std::move(report));
    }
  }

  nlohmann::json& scan = report["scan"];
  const std::string before = scan.value("state", "");
  if (out.stack.was_finished && before == "completed") {
    out.report = report;  // nothing was lost; the report already says so
    return out;
  }
  const ClosedStack& c = out.stack.stack;
  scan["state"] = "interrupted";
  scan["reason"] = !(before == "running" || before.empty()) ? scan.value("reason", "")
                   : out.stack.was_finished
                       ? "the process writing this scan died after its stack was finished, before its report was "
                         "written; the stack is whole"
                       : "the process writing this scan died (crash, kill -9 or power loss); the stack was recovered";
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
