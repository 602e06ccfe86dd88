#include "pinhole/acquisition/daemon/live_event.hpp"

#include <algorithm>

namespace pinhole::acquisition::daemon {

namespace {
nlohmann::json object_numbers(const processing::ObjectMeasurement& o) {
  return {{"id", o.id},
          {"volume_um3", o.volume_um3},
          {"enclosed_volume_um3", o.enclosed_volume_um3},
          {"area_um2", o.area_um2},
          {"centroid_um", o.centroid_um},
          {"closed", o.closed},
          {"touches_border", o.touches_border}};
}

nlohmann::json listed_objects(std::vector<processing::ObjectMeasurement> objects) {
  if (objects.size() > kLiveObjectsListed) {
    std::partial_sort(
        objects.begin(), objects.begin() + kLiveObjectsListed, objects.end(),
        [](const auto& a, const auto& b) { return a.enclosed_volume_um3 > b.enclosed_volume_um3; });
    objects.resize(kLiveObjectsListed);
    std::sort(objects.begin(), objects.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });
  }
  nlohmann::json out = nlohmann::json::array();
  for (const auto& o : objects) out.push_back(object_numbers(o));
  return out;
}
}  // namespace

nlohmann::json live_event_json(const LiveMeasurement& live) {
  return {{"channel", live.channel},
          {"provisional", live.provisional},
          {"final", false},
          {"iso", live.iso},
          {"slices_seen", live.slices_seen},
          {"slices_planned", live.slices_planned},
          {"slabs_measured", live.slabs_measured},
          {"slabs_total", live.slabs_total},
          {"objects_total", live.objects.size()},
          {"objects", listed_objects(live.objects)}};
}

nlohmann::json live_event_json(const std::string& channel, const processing::MeasurementResult& r,
                               int slices) {
  return {{"channel", channel},
          {"provisional", false},
          {"final", true},
          {"iso", r.iso},
          {"slices_seen", slices},
          {"slices_planned", slices},
          {"slabs_measured", r.slabs_measured},
          {"slabs_total", r.slabs_total},
          {"objects_total", r.objects.size()},
          {"objects", listed_objects(r.objects)}};
}

}  // namespace pinhole::acquisition::daemon
