#pragma once
// What a time-lapse adds to reports: each track's numbers at one time point
// (from that point's scan report and the tracker's assignment), the report
// of the series, and its CSV with one row per track and point.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/object_tracking.hpp"

namespace pinhole::acquisition {

// The objects of `channel` in a scan report, as the tracker takes them.
std::vector<processing::ObjectMeasurement> report_objects(const nlohmann::json& report,
                                                          const std::string& channel);

// One entry per track at this point: {track, state, touches_border, and when
// it has an object: object_id, volume_um3, enclosed_volume_um3, area_um2,
// sphericity, centroid_um, and with truth: truth {object, compartment,
// volume_um3, area_um2}, error_pct {volume, area}}.
nlohmann::json track_numbers(const nlohmann::json& report, const std::string& channel,
                             const std::vector<processing::ObjectMeasurement>& objects,
                             const std::vector<processing::TrackPoint>& tracks);

// The report's `tracks`: per track id, its points in order, from the
// report's `points[]` (each with its `tracks`).
nlohmann::json tracks_by_id(const nlohmann::json& points);

// track,point,t_s,state,touches_border,object_id,volume_um3,enclosed_volume_um3,area_um2,sphericity,
// centroid_x_um,centroid_y_um,centroid_z_um,truth_object,truth_volume_um3,volume_error_pct
void write_tracks_csv(const std::filesystem::path& path, const nlohmann::json& points);

// The CLI's table at the end: one row per track.
std::string tracks_table(const nlohmann::json& report);

}  // namespace pinhole::acquisition
