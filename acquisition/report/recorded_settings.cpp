#include "pinhole/acquisition/report/recorded_settings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace pinhole::acquisition {
namespace {

// Shortest text that reads back as the same double.
std::string number(double v) {
  return fmt::format("{}", v);
}
std::string triple(const std::array<double, 3>& v) {
  return fmt::format("{},{},{}", v[0], v[1], v[2]);
}

[[noreturn]] void refuse(std::string_view key, std::string_view value, std::string_view expected) {
  throw std::invalid_argument(
      fmt::format("measurement setting {}=\"{}\": expected {}", key, value, expected));
}

std::optional<double> read_double(std::string_view text) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    return std::nullopt;
  return v;
}

double read_number(std::string_view key, std::string_view text, bool allow_zero,
                   std::string_view expected) {
  const auto v = read_double(text);
  if (!v || (allow_zero ? *v < 0 : *v <= 0)) refuse(key, text, expected);
  return *v;
}

int read_int(std::string_view key, std::string_view text, int lo, int hi) {
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
    refuse(key, text, fmt::format("an integer {}..{}", lo, hi));
  return v;
}

std::array<double, 3> read_triple(std::string_view key, std::string_view text, bool allow_zero) {
  const std::string_view expected =
      allow_zero ? "three numbers >= 0 \"x,y,z\"" : "three numbers > 0 \"x,y,z\"";
  std::array<double, 3> v{};
  std::size_t begin = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t end = i < 2 ? text.find(',', begin) : text.size();
    if (end == std::string_view::npos) refuse(key, text, expected);
    const auto x = read_double(text.substr(begin, end - begin));
    if (!x || (allow_zero ? *x < 0 : *x <= 0)) refuse(key, text, expected);
    v[i] = *x;
    begin = end + 1;
  }
  return v;
}

bool among(const std::vector<std::string_view>& keys, std::string_view key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

}  // namespace

KeyValues recorded_settings_pairs(const processing::MeasureSettings& s,
                                  std::string_view blur_sigma_source) {
  return {{"iso", s.iso ? number(*s.iso) : "auto"},
          {"auto_iso_stride", std::to_string(s.auto_iso_stride)},
          {"vertices", std::string(processing::to_string(s.vertices))},
          {"ambiguity", std::string(processing::to_string(s.ambiguity))},
          {"prefilter", std::string(processing::to_string(s.prefilter))},
          {"gaussian_sigma_um", triple(s.gaussian_sigma_um)},
          {"blur_sigma_um", s.blur_sigma_um ? triple(*s.blur_sigma_um) : "none"},
          {"blur_sigma_source", std::string(blur_sigma_source)},
          {"axial_scale", number(s.axial_scale)},
          {"min_object_um3", number(s.min_object_um3)},
          {"threads", std::to_string(s.threads)}};
}

RecordedSettings parse_recorded_settings(const KeyValues& pairs) {
  RecordedSettings r;
  processing::MeasureSettings& s = r.settings;
  for (const auto& [key, value] : pairs) {
    const bool known = among(kRecordedSettingKeys, key) || among(kRecordedCorrectionKeys, key);
    if (!known) {
      r.unknown_keys.push_back(key);
      continue;
    }
    if (!r.keys.insert(key).second)
      throw std::invalid_argument(fmt::format("measurement setting {} is given twice", key));
    if (key == "iso") {
      if (value == "auto") {
        s.iso.reset();
      } else if (const auto level = read_double(value)) {
        s.iso = *level;
      } else {
        refuse(key, value, "\"auto\" or a number");
      }
    } else if (key == "auto_iso_stride") {
      s.auto_iso_stride = read_int(key, value, 1, 1 << 20);
    } else if (key == "vertices") {
      const auto mode = processing::parse_vertex_mode(value);
      if (!mode) refuse(key, value, "exact or midpoint");
      s.vertices = *mode;
    } else if (key == "ambiguity") {
      const auto mode = processing::parse_ambiguity_mode(value);
      if (!mode) refuse(key, value, "asymptotic, larger-volume or smaller-volume");
      s.ambiguity = *mode;
    } else if (key == "prefilter") {
      const auto filter = processing::parse_prefilter(value);
      if (!filter) refuse(key, value, "none, median-2d, median-3d or gaussian-3d");
      s.prefilter = *filter;
    } else if (key == "gaussian_sigma_um") {
      s.gaussian_sigma_um = read_triple(key, value, false);
    } else if (key == "blur_sigma_um") {
      if (value == "none") {
        s.blur_sigma_um.reset();
      } else {
        s.blur_sigma_um = read_triple(key, value, true);
      }
    } else if (key == "blur_sigma_source") {
      r.blur_sigma_source = value;
    } else if (key == "axial_scale") {
      s.axial_scale = read_number(key, value, false, "a number > 0");
    } else if (key == "min_object_um3") {
      s.min_object_um3 = read_number(key, value, true, "a number >= 0");
    } else if (key == "unmix_matrix") {
      if (value.empty()) refuse(key, value, "a file name");
      r.unmix_matrix = value;
    } else if (key == "bleach_passes") {
      r.bleach_passes = read_int(key, value, 2, 1 << 20);
    } else if (key == "threads") {
      s.threads = read_int(key, value, 1, 64);
    }
  }
  return r;
}

}  // namespace pinhole::acquisition
