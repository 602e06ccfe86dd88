#include "length_units.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <string>
#include <utility>

namespace pinhole::acquisition::detail {

std::optional<double> micrometres_per(std::string_view unit) {
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.front()))) unit.remove_prefix(1);
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.back()))) unit.remove_suffix(1);

  // Case matters: "Mm" is megametre, "mm" millimetre; only the word forms fold case.
  static constexpr std::array<std::pair<std::string_view, double>, 22> kUnits{{
      {"\u00B5m", 1.0},    {"\u03BCm", 1.0},  {"um", 1.0},       {"\\u00B5m", 1.0},
      {"\\u03BCm", 1.0},   {"nm", 1e-3},      {"pm", 1e-6},      {"\u00C5", 1e-4},
      {"\u212B", 1e-4},    {"mm", 1e3},       {"cm", 1e4},       {"dm", 1e5},
      {"m", 1e6},          {"km", 1e9},       {"in", 25400.0},   {"ft", 304800.0},
      {"mil", 25.4},       {"thou", 25.4},    {"pt", 25400.0 / 72.0},
      {"fm", 1e-9},        {"am", 1e-12},     {"Mm", 1e12},
  }};
  for (const auto& [name, um] : kUnits)
    if (unit == name) return um;

  std::string lower(unit);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (lower == "micron" || lower == "microns" || lower == "micrometer" || lower == "micrometre" ||
      lower == "micrometers" || lower == "micrometres")
    return 1.0;
  if (lower == "nanometer" || lower == "nanometre" || lower == "nanometers" || lower == "nanometres")
    return 1e-3;
  if (lower == "millimeter" || lower == "millimetre" || lower == "millimeters" || lower == "millimetres")
    return 1e3;
  if (lower == "inch" || lower == "inches") return 25400.0;
  return std::nullopt;
}

}  // namespace pinhole::acquisition::detail
