#pragma once
// The data of a `live` event: a channel's objects measured so far (docs/api.md).

#include <nlohmann/json.hpp>

#include "pinhole/acquisition/engine/live_measurement.hpp"
#include "pinhole/processing/object_measurement.hpp"

namespace pinhole::acquisition::daemon {

// At most this many objects, the largest by enclosed volume (objects_total counts them all).
inline constexpr std::size_t kLiveObjectsListed = 100;

nlohmann::json live_event_json(const LiveMeasurement& live);
// The final result as a `live` event: provisional false, every slab measured.
nlohmann::json live_event_json(const std::string& channel,
                               const processing::MeasurementResult& final_result, int slices);

}  // namespace pinhole::acquisition::daemon
