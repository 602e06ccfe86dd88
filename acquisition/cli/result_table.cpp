#include "result_table.hpp"

#include <string>

#include <fmt/format.h>

namespace pinhole::cli {

namespace {

void print_objects(std::FILE* out, const nlohmann::json& report) {
  const auto& objects = report.at("objects");
  if (objects.empty()) {
    // A plan that measures no channel has no settings at all: say so rather than fail.
    const nlohmann::json& settings = report.contains("settings") ? report["settings"] : nlohmann::json();
    if (!settings.is_object()) {
      std::fprintf(out, "no channel measured\n");
      return;
    }
    const nlohmann::json iso = settings.value("iso", nlohmann::json());
    std::fprintf(out, "no objects found (iso %s)\n",
                 iso.is_number() ? fmt::format("{:g}", iso.get<double>()).c_str() : iso.dump().c_str());
    return;
  }
  const bool has_truth = report.contains("truth");
  std::fprintf(out, "%-8s %-4s %12s %12s %12s", "channel", "obj", "volume_um3", "enclosed_um3",
               "area_um2");
  if (has_truth) std::fprintf(out, " %12s %9s %12s %9s  %s", "truth_V_um3", "V_err", "truth_A_um2", "A_err", "truth");
  std::fprintf(out, "\n");
  for (const auto& o : objects) {
    const std::string channel = o.at("channel");
    const int id = o.at("id");
    std::fprintf(out, "%-8s %-4d %12.2f %12.2f %12.2f", channel.c_str(), id,
                 o.at("volume_um3").get<double>(), o.at("enclosed_volume_um3").get<double>(),
                 o.at("area_um2").get<double>());
    if (has_truth) {
      for (const auto& e : report.at("error_pct")) {
        if (e.at("object_id") != id || e.at("channel") != channel) continue;
        const std::string name = e.at("truth");
        for (const auto& t : report.at("truth")) {
          if (t.at("object").get<std::string>() + "/" + t.at("compartment").get<std::string>() != name) continue;
          // A shell's area error is against its outer surface, not the record's inner + outer.
          const double truth_area = t.value("outer_area_um2", t.at("area_um2").get<double>());
          std::fprintf(out, " %12.2f %+8.3f%% %12.2f %+8.3f%%  %s", t.at("volume_um3").get<double>(),
                       e.at("volume").get<double>(), truth_area,
                       e.at("area").get<double>(), name.c_str());
          break;
        }
      }
    }
    if (report.contains("unmatched")) {
      for (const auto& u : report.at("unmatched")) {
        if (u.at("object_id") == id && u.at("channel") == channel) std::fprintf(out, "  (no truth match)");
      }
    }
    if (o.at("touches_border").get<bool>()) std::fprintf(out, "  (touches border)");
    std::fprintf(out, "\n");
  }
}

// The objects min_object_um3 left out, per channel: counted, so say how many.
void print_small_objects(std::FILE* out, const nlohmann::json& report) {
  if (!report.contains("small_objects") || !report["small_objects"].is_object()) return;
  if (!report.contains("settings") || !report["settings"].is_object()) return;
  const double floor = report["settings"].value("min_object_um3", 0.0);
  for (const auto& [channel, n] : report["small_objects"].items()) {
    if (!n.is_number_integer() || n.get<int>() == 0) continue;
    std::fprintf(out, "%s: %d objects under min_object_um3 %g um3 not listed (--min-object-um3 0 lists them)\n",
                 channel.c_str(), n.get<int>(), floor);
  }
}

}  // namespace

void print_result_table(std::FILE* out, const nlohmann::json& report) {
  print_objects(out, report);
  print_small_objects(out, report);
}

}  // namespace pinhole::cli
