#include "chondron_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>

namespace pinhole::cli {

void print_chondron_table(std::FILE* out, const nlohmann::json& report) {
  if (!report.contains("chondron") || !report["chondron"].is_object()) return;
  const nlohmann::json& c = report["chondron"];
  const std::string cell = c.value("cell_channel", "cell"),
                    capsule = c.value("capsule_channel", "capsule");
  const nlohmann::json chondrons = c.value("chondrons", nlohmann::json::array());
  const bool has_truth = std::any_of(chondrons.begin(), chondrons.end(),
                                     [](const auto& x) { return x.contains("truth"); });
  std::string head =
      fmt::format("\n{:<9} {:>9} {:>12} {:>12} {:>12} {:>12}", "chondron", "cell_obj",
                  "capsule_obj", "cell_um3", "total_um3", "pericell_um3");
  if (has_truth)
    head += fmt::format(" {:>9} {:>9} {:>9}  {}", "cell_err", "total_err", "peri_err", "truth");
  std::fprintf(out, "%s\n", head.c_str());
  int n = 0;
  for (const auto& x : chondrons) {
    std::string row = fmt::format("{:<9} {:>9} {:>12} {:>12.2f} {:>12.2f} {:>12.2f}", ++n,
                                  cell + " " + std::to_string(x.value("cell_object", 0)),
                                  capsule + " " + std::to_string(x.value("capsule_object", 0)),
                                  x.value("cell_volume_um3", 0.0), x.value("total_volume_um3", 0.0),
                                  x.value("pericellular_volume_um3", 0.0));
    if (x.contains("error_pct")) {
      const nlohmann::json& e = x["error_pct"];
      row += fmt::format(" {:>+8.3f}% {:>+8.3f}% {:>+8.3f}%  {}", e.value("cell", 0.0),
                         e.value("total", 0.0), e.value("pericellular", 0.0),
                         x["truth"].value("object", ""));
    }
    std::fprintf(out, "%s\n", row.c_str());
  }
  if (chondrons.empty()) std::fprintf(out, "(no cell paired with a capsule)\n");
  for (const auto& u : c.value("unpaired", nlohmann::json::array())) {
    std::fprintf(out, "unpaired %s object %d: %s\n", u.value("channel", "").c_str(),
                 u.value("object_id", 0), u.value("reason", "").c_str());
  }
}

}  // namespace pinhole::cli
