#include "imagej_description.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace pinhole::acquisition::detail {

bool is_imagej_description(std::string_view description) { return description.starts_with("ImageJ="); }

ImageJDescription parse_imagej_description(std::string_view description) {
  ImageJDescription out;
  while (!description.empty()) {
    const auto end = description.find('\n');
    std::string_view line = description.substr(0, end);
    description = end == std::string_view::npos ? std::string_view{} : description.substr(end + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto eq = line.find('=');
    if (eq == std::string_view::npos || eq == 0) continue;
    out.values.emplace(std::string(line.substr(0, eq)), std::string(line.substr(eq + 1)));
  }
  return out;
}

std::optional<std::string> ImageJDescription::text(std::string_view key) const {
  const auto it = values.find(key);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

std::optional<long long> ImageJDescription::integer(std::string_view key) const {
  const auto t = text(key);
  if (!t) return std::nullopt;
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(t->data(), t->data() + t->size(), v);
  if (ec != std::errc() || ptr != t->data() + t->size())
    throw std::runtime_error(fmt::format("ImageJ description: {}={} is not an integer", key, *t));
  return v;
}

std::optional<double> ImageJDescription::number(std::string_view key) const {
  const auto t = text(key);
  if (!t) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(t->c_str(), &end);
  if (end == t->c_str() || *end != '\0' || !std::isfinite(v))
    throw std::runtime_error(fmt::format("ImageJ description: {}={} is not a number", key, *t));
  return v;
}

}  // namespace pinhole::acquisition::detail
