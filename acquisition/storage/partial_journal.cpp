#include "partial_journal.hpp"

#include <zlib.h>

#include <nlohmann/json.hpp>

namespace pinhole::acquisition::detail {

namespace {
constexpr const char* kFormat = "pinhole-partial-plane/1";

nlohmann::json layout_json(const StackLayout& L) {
  nlohmann::json channels = nlohmann::json::array();
  for (const StackChannel& c : L.channels) {
    nlohmann::json j = {{"name", c.name}, {"fluor", c.fluor}};
    if (c.excitation_nm) j["excitation_nm"] = *c.excitation_nm;
    if (c.emission_nm) j["emission_nm"] = *c.emission_nm;
    if (!c.measurement.empty()) j["measurement"] = c.measurement;  // [[key, value], ...]
    channels.push_back(j);
  }
  nlohmann::json j = {{"width", L.width},           {"height", L.height},
                      {"format", L.format == drivers::PixelFormat::Mono16 ? "mono16" : "mono8"},
                      {"size_z", L.size_z},         {"size_c", L.size_c},
                      {"pixel_x_um", L.pixel_x_um}, {"pixel_y_um", L.pixel_y_um},
                      {"step_z_um", L.step_z_um},   {"channels", channels},
                      {"image_name", L.image_name}};
  if (L.acquisition_date) j["acquisition_date"] = *L.acquisition_date;
  if (L.description) j["description"] = *L.description;
  return j;
}

StackLayout layout_from(const nlohmann::json& j) {
  StackLayout L;
  L.width = j.at("width").get<std::uint32_t>();
  L.height = j.at("height").get<std::uint32_t>();
  L.format = j.at("format").get<std::string>() == "mono16" ? drivers::PixelFormat::Mono16 : drivers::PixelFormat::Mono8;
  L.size_z = j.at("size_z").get<int>();
  L.size_c = j.at("size_c").get<int>();
  L.pixel_x_um = j.at("pixel_x_um").get<double>();
  L.pixel_y_um = j.at("pixel_y_um").get<double>();
  L.step_z_um = j.at("step_z_um").get<double>();
  for (const auto& c : j.at("channels")) {
    StackChannel ch{c.at("name").get<std::string>(), c.at("fluor").get<std::string>(), std::nullopt, std::nullopt};
    if (c.contains("excitation_nm")) ch.excitation_nm = c["excitation_nm"].get<double>();
    if (c.contains("emission_nm")) ch.emission_nm = c["emission_nm"].get<double>();
    if (c.contains("measurement")) ch.measurement = c["measurement"].get<KeyValues>();
    L.channels.push_back(ch);
  }
  L.image_name = j.at("image_name").get<std::string>();
  if (j.contains("acquisition_date")) L.acquisition_date = j["acquisition_date"].get<std::string>();
  if (j.contains("description")) L.description = j["description"].get<std::string>();
  validate(L);  // std::invalid_argument for nonsense, caught below like any damage
  return L;
}

// A device a plane names (FrameMeta::detector, ::stage), so a recovered stack
// has the same OME Instrument as a finished one.
nlohmann::json device_json(const drivers::FrameDevice& d) {
  const drivers::DeviceIdentity& id = d.identity;
  return {{"driver", d.driver},   {"name", d.name},         {"vendor", id.vendor},        {"model", id.model},
          {"serial", id.serial},  {"firmware", id.firmware}, {"connection", id.connection},
          {"type", d.type}};
}

drivers::FrameDevice device_from(const nlohmann::json& j) {
  drivers::FrameDevice d;
  d.driver = j.at("driver").get<std::string>();
  d.name = j.value("name", "");
  d.identity = {j.value("vendor", ""), j.value("model", ""), j.value("serial", ""), j.value("firmware", ""),
                j.value("connection", "")};
  d.type = j.value("type", "");
  return d;
}

nlohmann::json objective_json(const drivers::FrameObjective& o) {
  return {{"manufacturer", o.manufacturer}, {"model", o.model}, {"serial", o.serial},         {"magnification", o.magnification},
          {"na", o.na},                     {"immersion", o.immersion}, {"correction", o.correction}};
}

drivers::FrameObjective objective_from(const nlohmann::json& j) {
  return {j.value("manufacturer", ""), j.value("model", ""),     j.value("serial", ""),    j.value("magnification", 0.0),
          j.value("na", 0.0),          j.value("immersion", ""), j.value("correction", "")};
}

const char* compression_name(TiffCompression c) {
  return c == TiffCompression::Lzw ? "lzw" : c == TiffCompression::Deflate ? "deflate" : "none";
}
}  // namespace

std::string to_journal(const JournalEntry& e) {
  const drivers::FrameMeta& m = e.meta;
  nlohmann::json j = {{"format", kFormat},
                      {"z", e.index.z},
                      {"c", e.index.c},
                      {"crc32", e.crc32},
                      {"compression", compression_name(e.compression)},
                      {"meta",
                       {{"sequence", m.sequence},         {"channel", m.channel},
                        {"pass", m.pass},                 {"pass_slice", m.pass_slice},
                        {"z_commanded_um", m.z_commanded_um}, {"z_readback_um", m.z_readback_um},
                        {"exposure_us", m.exposure_us},   {"gain", m.gain},
                        {"offset", m.offset},             {"laser_line_nm", m.laser_line_nm},
                        {"laser_power_pct", m.laser_power_pct}, {"detector_time_s", m.detector_time_s},
                        {"scan_time_s", m.scan_time_s}}}};
  if (e.layout) {
    j["layout"] = layout_json(*e.layout);
    // The devices are the same for the whole scan: said once, with the layout
    // (which recovery needs anyway), so every plane's entry stays small.
    if (!m.detector.empty()) j["meta"]["detector"] = device_json(m.detector);
    if (!m.stage.empty()) j["meta"]["stage"] = device_json(m.stage);
    if (m.objective) j["meta"]["objective"] = objective_json(*m.objective);
  }
  return j.dump();
}

std::optional<JournalEntry> parse_journal(const std::string& text) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("format", "") != kFormat) return std::nullopt;
    JournalEntry e;
    e.index = {j.at("z").get<int>(), j.at("c").get<int>()};
    e.crc32 = j.at("crc32").get<std::uint32_t>();
    const std::string c = j.at("compression").get<std::string>();
    e.compression = c == "lzw" ? TiffCompression::Lzw : c == "deflate" ? TiffCompression::Deflate : TiffCompression::None;
    const nlohmann::json& m = j.at("meta");
    e.meta.sequence = m.at("sequence").get<std::uint64_t>();
    e.meta.channel = m.at("channel").get<std::string>();
    e.meta.channel_index = e.index.c;
    e.meta.grid_index = e.index.z;
    e.meta.pass = m.at("pass").get<int>();
    e.meta.pass_slice = m.at("pass_slice").get<int>();
    e.meta.z_commanded_um = m.at("z_commanded_um").get<double>();
    e.meta.z_readback_um = m.at("z_readback_um").get<double>();
    e.meta.exposure_us = m.at("exposure_us").get<double>();
    e.meta.gain = m.at("gain").get<double>();
    e.meta.offset = m.at("offset").get<double>();
    e.meta.laser_line_nm = m.at("laser_line_nm").get<double>();
    e.meta.laser_power_pct = m.at("laser_power_pct").get<double>();
    e.meta.detector_time_s = m.at("detector_time_s").get<double>();
    e.meta.scan_time_s = m.at("scan_time_s").get<double>();
    if (m.contains("detector")) e.meta.detector = device_from(m["detector"]);  // absent in older files
    if (m.contains("stage")) e.meta.stage = device_from(m["stage"]);
    if (m.contains("objective")) e.meta.objective = objective_from(m["objective"]);
    if (j.contains("layout")) e.layout = layout_from(j["layout"]);
    return e;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::uint32_t pixel_crc32(const std::uint8_t* data, std::size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (size > 0) {
    const auto n = static_cast<uInt>(std::min<std::size_t>(size, 1u << 30));
    crc = crc32(crc, data, n);
    data += n;
    size -= n;
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace pinhole::acquisition::detail
