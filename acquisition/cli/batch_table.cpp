#include "batch_table.hpp"

#include <fmt/format.h>

#include <array>

namespace pinhole::cli {
namespace {

using nlohmann::json;

// Per-object columns: the report's key and, for arrays, which element.
struct Column {
  const char* name;
  const char* key;
  int index = -1;     // element of an array value
  int subindex = -1;  // element of that element (bbox_um: [min, max] of [x, y, z])
};

constexpr std::array kObjectColumns{
    Column{"object", "id"},
    Column{"volume_um3", "volume_um3"},
    Column{"enclosed_volume_um3", "enclosed_volume_um3"},
    Column{"area_um2", "area_um2"},
    Column{"sphericity", "sphericity"},
    Column{"centroid_x_um", "centroid_um", 0},
    Column{"centroid_y_um", "centroid_um", 1},
    Column{"centroid_z_um", "centroid_um", 2},
    Column{"bbox_min_x_um", "bbox_um", 0, 0},
    Column{"bbox_min_y_um", "bbox_um", 0, 1},
    Column{"bbox_min_z_um", "bbox_um", 0, 2},
    Column{"bbox_max_x_um", "bbox_um", 1, 0},
    Column{"bbox_max_y_um", "bbox_um", 1, 1},
    Column{"bbox_max_z_um", "bbox_um", 1, 2},
    Column{"voxels", "voxels"},
    Column{"touches_border", "touches_border"},
    Column{"below_resolution", "below_resolution"},
    Column{"object_iso", "iso"},
    Column{"volume_correction_um3", "volume_correction_um3"},
    Column{"area_correction_um2", "area_correction_um2"},
};
constexpr std::array kSettingColumns{"method",   "iso",       "prefilter",      "blur_sigma_um",
                                     "vertices", "ambiguity", "min_object_um3", "axial_scale"};

std::string cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_float()) return fmt::format("{}", v.get<double>());
  if (v.is_number()) return v.dump();
  if (v.is_array()) {  // "x y z": one cell, no separator of the CSV's own
    std::string out;
    for (const auto& e : v) out += (out.empty() ? "" : " ") + cell(e);
    return out;
  }
  const std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

json column_value(const json& object, const Column& c) {
  if (!object.contains(c.key)) return nullptr;
  json v = object[c.key];
  if (c.index >= 0)
    v = v.is_array() && v.size() > std::size_t(c.index) ? v[std::size_t(c.index)] : json();
  if (c.subindex >= 0)
    v = v.is_array() && v.size() > std::size_t(c.subindex) ? v[std::size_t(c.subindex)] : json();
  return v;
}

}  // namespace

std::string csv_header() {
  std::string h = "file,channel";
  for (const Column& c : kObjectColumns) h += std::string(",") + c.name;
  for (const char* s : kSettingColumns) h += std::string(",") + s;
  return h + "\n";
}

std::string csv_rows(const std::string& file, const std::string& channel, const json& report) {
  const json& settings = report.contains("settings") ? report["settings"] : json::object();
  std::string settings_cells;
  for (const char* s : kSettingColumns) settings_cells += "," + cell(settings.value(s, json()));
  const json& objects = report.contains("objects") ? report["objects"] : json::array();
  std::string out;
  const auto row = [&](const json* object) {
    out += cell(file) + "," + cell(channel);
    for (const Column& c : kObjectColumns)
      out += "," + (object ? cell(column_value(*object, c)) : std::string());
    out += settings_cells + "\n";
  };
  for (const auto& o : objects) row(&o);
  if (objects.empty()) row(nullptr);
  return out;
}

std::string jsonl_rows(const std::string& file, const std::string& channel, const json& report) {
  const json& objects = report.contains("objects") ? report["objects"] : json::array();
  const json settings = report.contains("settings") ? report["settings"] : json::object();
  std::string out;
  for (const auto& o : objects) {
    json object = o;
    object.erase("channel");
    out += json{{"file", file}, {"channel", channel}, {"object", object}, {"settings", settings}}
               .dump() +
           "\n";
  }
  if (objects.empty())
    out += json{{"file", file}, {"channel", channel}, {"object", nullptr}, {"settings", settings}}
               .dump() +
           "\n";
  return out;
}

}  // namespace pinhole::cli
