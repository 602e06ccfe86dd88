#include "pinhole/acquisition/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "pinhole/acquisition/report/truth_matching.hpp"

namespace pinhole::acquisition {

using nlohmann::json;

double error_pct(double measured, double truth) { return 100.0 * (measured - truth) / truth; }

namespace {

// A channel without signal still measures something: its noise, as many specks
// none bigger than a few voxels or thicker than the blur resolves (or, with a
// min_object_um3 floor, only specks under it). Named here, because the level's
// own notes describe a histogram, not the cause.
constexpr int kNoiseObjectCount = 20;
constexpr double kNoiseObjectVoxels = 8;  // a 2 x 2 x 2 cube

std::optional<std::string> noise_warning(const ChannelMeasurement& c, const StackDescription& stack) {
  const auto& objects = c.result.objects;
  const int count = static_cast<int>(objects.size()) + c.result.small_objects;
  if (count < kNoiseObjectCount) return std::nullopt;
  const double voxel_um3 = stack.voxel_um[0] * stack.voxel_um[1] * stack.voxel_um[2];
  const std::string advice =
      ": this is what a channel without signal measures (its noise); check its laser line, power, gain and "
      "emission band";
  if (objects.empty()) {
    return fmt::format("{}: no object of {:g} um3 or more, {} smaller ones{}", c.channel, c.settings.min_object_um3,
                       c.result.small_objects, advice);
  }
  const bool specks = std::all_of(objects.begin(), objects.end(), [&](const processing::ObjectMeasurement& o) {
    return o.below_resolution || o.volume_um3 < kNoiseObjectVoxels * voxel_um3;
  });
  if (!specks) return std::nullopt;
  return fmt::format("{}: {} objects, none bigger than {:g} voxels or thicker than the blur resolves{}", c.channel,
                     objects.size(), kNoiseObjectVoxels, advice);
}

}  // namespace

json object_json(const std::string& channel, const processing::ObjectMeasurement& o) {
  return json{{"id", o.id},
              {"channel", channel},
              {"volume_um3", o.volume_um3},
              {"enclosed_volume_um3", o.enclosed_volume_um3},
              {"area_um2", o.area_um2},
              {"centroid_um", o.centroid_um},
              {"bbox_um", json::array({o.bbox_min_um, o.bbox_max_um})},
              {"voxels", o.voxels},
              {"sphericity", o.sphericity},
              {"touches_border", o.touches_border},
              {"closed", o.closed},
              // The level the numbers are for: the channel's, or the object's
              // own when the auto iso reads its rim (docs/measurement.md).
              {"iso", o.iso},
              // What the blur-bias correction added (already in volume/area): the
              // iso-surface itself (e.g. a mesh file) holds the numbers without it.
              {"volume_correction_um3", o.volume_correction_um3},
              {"area_correction_um2", o.area_correction_um2},
              // Thinner than the blur resolves: listed uncorrected.
              {"below_resolution", o.below_resolution}};
}

json measurement_report(const StackDescription& stack,
                        const std::vector<ChannelMeasurement>& channels,
                        const std::vector<drivers::GroundTruth>& truth) {
  json report;
  report["schema"] = kReportSchema;
  report["stack"] = {{"path", stack.path.string()},
                     {"size_x", stack.size_x},
                     {"size_y", stack.size_y},
                     {"size_z", stack.size_z},
                     {"voxel_um", stack.voxel_um},
                     {"channels", stack.channels}};

  // Settings the channels share are reported once; iso is per channel when several are measured.
  json settings;
  json isos = json::object();
  for (const auto& c : channels) isos[c.channel] = c.result.iso;
  if (!channels.empty()) {
    const auto& s = channels.front().settings;
    const auto& dividing = channels.front().dividing_cubes;
    settings["iso"] = channels.size() == 1 ? json(channels.front().result.iso) : isos;
    settings["iso_mode"] = s.iso ? "value" : "auto";
    settings["method"] = dividing ? "dividing-cubes" : "marching-cubes";
    if (dividing) {
      // The smallest cube's edge, 1 / 2^levels of a voxel's; the surface
      // options below have no meaning for it.
      settings["min_cube_levels"] = dividing->levels;
      settings["min_cube_voxels"] = processing::min_cube_fraction(dividing->levels);
    }
    settings["vertices"] = dividing ? json(nullptr) : json(processing::to_string(s.vertices));
    settings["ambiguity"] = dividing ? json(nullptr) : json(processing::to_string(s.ambiguity));
    settings["prefilter"] = processing::to_string(s.prefilter);
    const auto& local_operator = channels.front().local_operator;
    settings["local_operator"] = local_operator ? json(processing::to_string(*local_operator)) : json(nullptr);
    settings["gaussian_sigma_um"] = dividing ? json(nullptr) : json(s.gaussian_sigma_um);
    settings["blur_sigma_um"] = s.blur_sigma_um ? json(*s.blur_sigma_um) : json(nullptr);
    settings["axial_scale"] = s.axial_scale;
    settings["min_object_um3"] = s.min_object_um3;
    settings["auto_iso_stride"] = s.auto_iso_stride;  // auto iso from every n-th slice (pass 1 of n)
    settings["threads"] = s.threads;  // the measurer's; the numbers do not depend on it
    if (!channels.front().settings_source.empty()) settings["settings_source"] = channels.front().settings_source;
  }
  report["settings"] = settings;

  json objects = json::array();
  json errors = json::array();
  json unmatched = json::array();
  json small = json::object();
  json warnings = json::array();
  const std::vector<TruthShape> shapes = truth_shapes(in_stack_frame(truth, stack.origin_um));
  for (const auto& c : channels) {
    small[c.channel] = c.result.small_objects;
    if (const auto noise = noise_warning(c, stack)) warnings.push_back(*noise);
    for (const auto& w : c.result.warnings) warnings.push_back(c.channel + ": " + w);
    const std::vector<TruthMatch> matches = match_channel(c.dye, c.result.objects, shapes);
    for (std::size_t i = 0; i < c.result.objects.size(); ++i) {
      const auto& o = c.result.objects[i];
      objects.push_back(object_json(c.channel, o));
      if (const TruthShape* t = matches[i].truth) {
        // Material against the compartment, the outer surface against its outer surface.
        errors.push_back({{"object_id", o.id},
                          {"channel", c.channel},
                          {"truth", t->label()},
                          {"volume", error_pct(o.volume_um3, t->record.volume_um3)},
                          {"enclosed_volume", error_pct(o.enclosed_volume_um3, t->enclosed_volume_um3)},
                          {"area", error_pct(o.area_um2, t->outer_area_um2)}});
      } else if (!truth.empty()) {
        unmatched.push_back({{"object_id", o.id}, {"channel", c.channel}, {"reason", matches[i].reason}});
      }
    }
  }
  report["objects"] = objects;
  report["small_objects"] = small;
  report["warnings"] = warnings;
  if (!truth.empty()) {
    json t = json::array();
    for (const auto& shape : shapes) {
      const auto& r = shape.record;
      t.push_back({{"object", r.object},
                   {"compartment", r.compartment},
                   {"dye", r.dye},
                   {"volume_um3", r.volume_um3},
                   {"area_um2", r.area_um2},
                   {"enclosed_volume_um3", shape.enclosed_volume_um3},
                   {"outer_area_um2", shape.outer_area_um2},
                   {"centroid_um", r.centroid_um}});
    }
    report["truth"] = t;
    report["error_pct"] = errors;
    report["unmatched"] = unmatched;
  }
  return report;
}

}  // namespace pinhole::acquisition
