#include "documented_figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>

#include "run_command.hpp"

namespace pinhole::test {

using nlohmann::json;

std::vector<DocumentedFigure> documented_figures(const std::string& plan) {
  // A number as the docs write it: Unicode minus or ASCII sign, digits, a
  // point; the patterns are matched with every run of white space as one space.
  // (The minus is three bytes, so an alternative, not a bracket.)
  const std::string n = R"(((?:−|[+-])?[0-9]+(?:\.[0-9]+)?))";
  const std::map<std::string, std::vector<DocumentedFigure>> figures = {
      {"bead-dual-pass",
       {{"docs/measurement.md",
         "as the scan takes it, gives " + n + " % volume / " + n + " % area",
         {{"bead-dual-pass", "error_pct[0].volume"}, {"bead-dual-pass", "error_pct[0].area"}}}}},
      {"bead-gain-series",
       {{"docs/scan-plans.md",
         "reading volume\\s*" + n + ", " + n + ", " + n + " and " + n + " % against truth",
         {{"bead-gain-400", "error_pct[0].volume"},
          {"bead-gain-450", "error_pct[0].volume"},
          {"bead-gain-500", "error_pct[0].volume"},
          {"bead-gain-550", "error_pct[0].volume"}}},
        {"docs/scan-plans.md",
         "\\(area " + n + ", " + n + ", " + n + " and " + n + "\\s*%\\)",
         {{"bead-gain-400", "error_pct[0].area"},
          {"bead-gain-450", "error_pct[0].area"},
          {"bead-gain-500", "error_pct[0].area"},
          {"bead-gain-550", "error_pct[0].area"}}},
        {"docs/scan-plans.md",
         "auto iso follows the signal \\(" + n + ", " + n + ", " + n + "\\s*ADU\\)",
         {{"bead-gain-400", "settings.iso"},
          {"bead-gain-450", "settings.iso"},
          {"bead-gain-500", "settings.iso"}}}}},
      {"chondron-two-channel",
       {{"docs/scan-plans.md",
         "gives cell " + n + " %, total\\s*" + n + " %, pericellular " + n + " %",
         {{"chondron-two-channel", "chondron.chondrons[0].error_pct.cell"},
          {"chondron-two-channel", "chondron.chondrons[0].error_pct.total"},
          {"chondron-two-channel", "chondron.chondrons[0].error_pct.pericellular"}}}}},
      {"bead-layered-two-channel",
       {{"docs/scan-plans.md",
         "green layer-5, layer-3, layer-1 at " + n + ", " + n + ", " + n +
             " % volume, red layer-4, layer-2 at " + n + ", " + n + " %",
         {{"bead-layered-two-channel", "error_pct[truth=bead-1/layer-5].volume"},
          {"bead-layered-two-channel", "error_pct[truth=bead-1/layer-3].volume"},
          {"bead-layered-two-channel", "error_pct[truth=bead-1/layer-1].volume"},
          {"bead-layered-two-channel", "error_pct[truth=bead-1/layer-4].volume"},
          {"bead-layered-two-channel", "error_pct[truth=bead-1/layer-2].volume"}}}}},
  };
  const auto it = figures.find(plan);
  return it == figures.end() ? std::vector<DocumentedFigure>{} : it->second;
}

namespace {

// The value at `path` (ReportValue::path) in `report`, or null.
const json* at_path(const json& report, const std::string& path) {
  const json* node = &report;
  std::size_t from = 0;
  while (node && from <= path.size()) {
    const std::size_t dot = path.find('.', from);
    const std::string part =
        path.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    from = dot == std::string::npos ? path.size() + 1 : dot + 1;
    const std::size_t open = part.find('[');
    const std::string key = part.substr(0, open);
    if (!node->is_object() || !node->contains(key)) return nullptr;
    node = &(*node)[key];
    if (open == std::string::npos) continue;
    const std::string inside = part.substr(open + 1, part.size() - open - 2);
    if (!node->is_array()) return nullptr;
    const std::size_t eq = inside.find('=');
    if (eq == std::string::npos) {
      const std::size_t i = std::stoul(inside);
      node = i < node->size() ? &(*node)[i] : nullptr;
      continue;
    }
    const std::string field = inside.substr(0, eq), want = inside.substr(eq + 1);
    const json* found = nullptr;
    for (const json& e : *node)
      if (e.is_object() && e.contains(field) && e[field].is_string() && e[field] == want)
        found = &e;
    node = found;
  }
  return node;
}

// The written number as a double, and half a unit of its last digit.
std::pair<double, double> written(std::string text) {
  const std::string minus = "−";
  if (text.rfind(minus, 0) == 0) text = "-" + text.substr(minus.size());
  const std::size_t point = text.find('.');
  const int decimals = point == std::string::npos ? 0 : int(text.size() - point - 1);
  return {std::stod(text), 0.5 * std::pow(10.0, -decimals) + 1e-9};
}

}  // namespace

int expect_documented_figures(const std::string& plan, const std::filesystem::path& source_dir,
                              const std::filesystem::path& reports_dir) {
  int checked = 0;
  std::map<std::string, json> reports;
  for (const DocumentedFigure& figure : documented_figures(plan)) {
    // Line breaks and indents as single spaces: a quoted sentence may wrap.
    const std::string text =
        std::regex_replace(read_text(source_dir / figure.doc), std::regex("\\s+"), " ");
    std::smatch m;
    if (!std::regex_search(text, m, std::regex(figure.pattern))) {
      ADD_FAILURE() << figure.doc << " no longer says what the figure list quotes: /"
                    << figure.pattern << "/";
      continue;
    }
    EXPECT_EQ(m.size(), figure.values.size() + 1) << figure.pattern;
    for (std::size_t i = 0; i < figure.values.size() && i + 1 < m.size(); ++i) {
      const ReportValue& v = figure.values[i];
      if (!reports.count(v.scan)) {
        reports[v.scan] = json::parse(read_text(reports_dir / (v.scan + ".report.json")));
      }
      const json* value = at_path(reports[v.scan], v.path);
      const auto [quoted, tolerance] = written(m[int(i) + 1].str());
      if (!value || !value->is_number()) {
        ADD_FAILURE() << v.scan << ".report.json has no number at " << v.path;
        continue;
      }
      EXPECT_NEAR(value->get<double>(), quoted, tolerance)
          << figure.doc << " quotes " << m[int(i) + 1].str() << " for " << v.scan << " " << v.path;
      ++checked;
    }
  }
  return checked;
}

}  // namespace pinhole::test
