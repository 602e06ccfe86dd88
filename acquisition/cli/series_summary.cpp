#include "series_summary.hpp"

#include <fmt/format.h>

namespace pinhole::cli {

namespace {

using nlohmann::json;

double iso_of(const json& report, const std::string& channel) {
  const json& iso = report["settings"].value("iso", json());
  if (iso.is_number()) return iso.get<double>();
  if (iso.is_object() && iso.contains(channel) && iso[channel].is_number()) return iso[channel].get<double>();
  return 0.0;
}

// The error entry of one object, if the report has truth and the object was matched.
const json* error_of(const json& report, const std::string& channel, int id) {
  if (!report.contains("error_pct")) return nullptr;
  for (const auto& e : report["error_pct"]) {
    if (e.at("channel") == channel && e.at("object_id") == id) return &e;
  }
  return nullptr;
}

}  // namespace

void print_series_summary(std::FILE* out, const std::string& series, const std::vector<SeriesEntry>& entries) {
  int completed = 0;
  for (const auto& e : entries) completed += e.state == "completed";
  std::fprintf(out, "\nseries %s: %d of %zu scans completed\n", series.c_str(), completed, entries.size());
  std::fprintf(out, "%s\n", fmt::format("{:<24} {:<10} {:>7} {:<8} {:>4} {:>8} {:>12} {:>11} {:>9} {:>9}  {}", "scan",
                                        "state", "frames", "channel", "obj", "iso", "volume_um3", "area_um2", "V_err",
                                        "A_err", "truth")
                                .c_str());
  for (const auto& e : entries) {
    const std::string head = fmt::format("{:<24} {:<10}", e.name, e.state);
    if (e.report.is_null()) {
      std::fprintf(out, "%s\n", head.c_str());
      continue;
    }
    const json& scan = e.report.value("scan", json::object());
    const std::string frames =
        fmt::format("{}/{}", scan.value("frames_acquired", 0), scan.value("frames_planned", 0));
    const json& objects = e.report.value("objects", json::array());
    if (objects.empty()) {
      std::fprintf(out, "%s %7s  (no objects found)\n", head.c_str(), frames.c_str());
      continue;
    }
    for (const auto& o : objects) {
      const std::string channel = o.at("channel");
      const int id = o.at("id");
      std::string row = fmt::format("{} {:>7} {:<8} {:>4} {:>8.2f} {:>12.2f} {:>11.2f}", head, frames, channel, id,
                                    iso_of(e.report, channel), o.at("volume_um3").get<double>(),
                                    o.at("area_um2").get<double>());
      if (const json* err = error_of(e.report, channel, id)) {
        row += fmt::format(" {:>+8.3f}% {:>+8.3f}%  {}", err->at("volume").get<double>(), err->at("area").get<double>(),
                           err->at("truth").get<std::string>());
      } else if (e.report.contains("truth")) {
        row += fmt::format(" {:>9} {:>9}  (no truth match)", "", "");
      }
      std::fprintf(out, "%s\n", row.c_str());
    }
  }
}

}  // namespace pinhole::cli
