#pragma once
// What the daemon tells of the instrument it drives: its devices and, where
// the driver knows it, the specimen's ground truth.

#include <nlohmann/json.hpp>

#include "pinhole/acquisition/engine/instrument.hpp"

namespace pinhole::acquisition::daemon {

// Each known object's volume and area (empty when the driver knows none).
nlohmann::json truth_json(const Instrument& instrument);

// Each device's role, name, driver and main properties.
nlohmann::json device_snapshot(Instrument& instrument);

}  // namespace pinhole::acquisition::daemon
