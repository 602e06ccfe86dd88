#include "pinhole/acquisition/report/time_lapse_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>

namespace pinhole::acquisition {

using nlohmann::json;

std::vector<processing::ObjectMeasurement> report_objects(const json& report,
                                                          const std::string& channel) {
  std::vector<processing::ObjectMeasurement> objects;
  if (!report.contains("objects")) return objects;
  for (const json& o : report["objects"]) {
    if (o.value("channel", "") != channel) continue;
    processing::ObjectMeasurement m;
    m.id = o.at("id").get<int>();
    m.volume_um3 = o.at("volume_um3").get<double>();
    m.enclosed_volume_um3 = o.at("enclosed_volume_um3").get<double>();
    m.area_um2 = o.at("area_um2").get<double>();
    m.centroid_um = o.at("centroid_um").get<std::array<double, 3>>();
    m.bbox_min_um = o.at("bbox_um").at(0).get<std::array<double, 3>>();
    m.bbox_max_um = o.at("bbox_um").at(1).get<std::array<double, 3>>();
    m.sphericity = o.at("sphericity").get<double>();
    m.touches_border = o.at("touches_border").get<bool>();
    objects.push_back(m);
  }
  return objects;
}

namespace {

// The truth compartment the report matched object `id` of `channel` with, and its errors.
const json* error_of(const json& report, const std::string& channel, int id) {
  if (!report.contains("error_pct")) return nullptr;
  for (const json& e : report["error_pct"]) {
    if (e.value("channel", "") == channel && e.value("object_id", -1) == id) return &e;
  }
  return nullptr;
}

const json* truth_record(const json& report, const std::string& object,
                         const std::string& compartment) {
  if (!report.contains("truth")) return nullptr;
  for (const json& t : report["truth"]) {
    if (t.value("object", "") == object && t.value("compartment", "") == compartment) return &t;
  }
  return nullptr;
}

std::string number_or_empty(const json& j, const char* key, const char* format = "{:.4f}") {
  if (!j.contains(key) || !j[key].is_number()) return "";
  return fmt::format(fmt::runtime(format), j[key].get<double>());
}

}  // namespace

json track_numbers(const json& report, const std::string& channel,
                   const std::vector<processing::ObjectMeasurement>& objects,
                   const std::vector<processing::TrackPoint>& tracks) {
  json out = json::array();
  for (const processing::TrackPoint& t : tracks) {
    json entry = {{"track", t.track_id},
                  {"state", processing::to_string(t.state)},
                  {"touches_border", t.touches_border}};
    // A merged track shares its object with its neighbour: no numbers of its own.
    if (t.object >= 0 && t.state != processing::TrackState::Merged) {
      const processing::ObjectMeasurement& o = objects[static_cast<std::size_t>(t.object)];
      entry["object_id"] = o.id;
      entry["volume_um3"] = o.volume_um3;
      entry["enclosed_volume_um3"] = o.enclosed_volume_um3;
      entry["area_um2"] = o.area_um2;
      entry["sphericity"] = o.sphericity;
      entry["centroid_um"] = o.centroid_um;
      if (const json* e = error_of(report, channel, o.id)) {
        const std::string name = e->value("truth", "");
        const auto slash = name.rfind('/');
        const std::string object = name.substr(0, slash),
                          compartment = slash == std::string::npos ? "" : name.substr(slash + 1);
        json truth = {{"object", object}, {"compartment", compartment}};
        if (const json* r = truth_record(report, object, compartment)) {
          truth["volume_um3"] = r->at("volume_um3");
          truth["area_um2"] = r->at("area_um2");
        }
        entry["truth"] = truth;
        entry["error_pct"] = {{"volume", e->at("volume")}, {"area", e->at("area")}};
      }
    } else if (t.object >= 0) {
      entry["merged_with_object_id"] = objects[static_cast<std::size_t>(t.object)].id;
    }
    out.push_back(entry);
  }
  return out;
}

json tracks_by_id(const json& points) {
  std::map<int, json> tracks;
  for (const json& p : points) {
    for (const json& t : p.at("tracks")) {
      json entry = t;
      entry.erase("track");
      entry["point"] = p.at("point");
      entry["t_s"] = p.at("t_s");
      tracks[t.at("track").get<int>()].push_back(entry);
    }
  }
  json out = json::array();
  for (auto& [id, entries] : tracks) {
    // The truth object it followed most often (one unless the track swapped).
    std::map<std::string, int> seen;
    for (const json& e : entries) {
      if (e.contains("truth")) ++seen[e["truth"].value("object", "")];
    }
    json track = {{"id", id}, {"points", entries}};
    if (!seen.empty()) {
      track["truth_object"] =
          std::max_element(seen.begin(), seen.end(), [](const auto& a, const auto& b) {
            return a.second < b.second;
          })->first;
      track["truth_objects_seen"] = static_cast<int>(seen.size());
    }
    out.push_back(track);
  }
  return out;
}

void write_tracks_csv(const std::filesystem::path& path, const json& points) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << "track,point,t_s,state,touches_border,object_id,volume_um3,enclosed_volume_um3,area_um2,"
         "sphericity,"
         "centroid_x_um,centroid_y_um,centroid_z_um,truth_object,truth_volume_um3,volume_error_"
         "pct\n";
  for (const json& p : points) {
    for (const json& t : p.at("tracks")) {
      std::string centroid = ",,";
      if (t.contains("centroid_um")) {
        const auto c = t["centroid_um"].get<std::array<double, 3>>();
        centroid = fmt::format("{:.4f},{:.4f},{:.4f}", c[0], c[1], c[2]);
      }
      const json truth = t.value("truth", json::object());
      const json error = t.value("error_pct", json::object());
      out << fmt::format("{},{},{:.3f},{},{},{},{},{},{},{},{},{},{},{}\n",
                         t.at("track").get<int>(), p.at("point").get<int>(),
                         p.at("t_s").get<double>(), t.at("state").get<std::string>(),
                         t.at("touches_border").get<bool>() ? 1 : 0,
                         t.contains("object_id") ? std::to_string(t["object_id"].get<int>()) : "",
                         number_or_empty(t, "volume_um3"),
                         number_or_empty(t, "enclosed_volume_um3"), number_or_empty(t, "area_um2"),
                         number_or_empty(t, "sphericity"), centroid, truth.value("object", ""),
                         number_or_empty(truth, "volume_um3"), number_or_empty(error, "volume"));
    }
  }
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

std::string tracks_table(const json& report) {
  std::string text =
      fmt::format("\n{:>5} {:<16} {:>6} {:>10} {:>10} {:>8} {:>10} {:>10}\n", "track", "cell",
                  "points", "first_um3", "peak_um3", "peak_s", "last_um3", "max|err|%");
  for (const json& track : report.at("tracks")) {
    int measured = 0;
    double first = NAN, last = NAN, peak = -1, peak_s = 0, worst = NAN;
    for (const json& p : track.at("points")) {
      if (!p.contains("volume_um3")) continue;
      const double v = p["volume_um3"].get<double>();
      if (measured++ == 0) first = v;
      last = v;
      if (v > peak) peak = v, peak_s = p.at("t_s").get<double>();
      if (p.contains("error_pct")) {
        const double e = std::abs(p["error_pct"]["volume"].get<double>());
        worst = std::isnan(worst) ? e : std::max(worst, e);
      }
    }
    text += fmt::format("{:>5} {:<16} {:>6} {:>10.1f} {:>10.1f} {:>8.0f} {:>10.1f} {:>10}\n",
                        track.at("id").get<int>(), track.value("truth_object", "-"), measured,
                        first, peak, peak_s, last,
                        std::isnan(worst) ? std::string("-") : fmt::format("{:.2f}", worst));
  }
  return text;
}

}  // namespace pinhole::acquisition
