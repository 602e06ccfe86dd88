#pragma once
// What the instrument adds to a scan report: which devices took the stack
// (`devices`: driver, name, vendor, model, serial, firmware, connection; the
// detector's frame and stream counters), and the ground truth the report may
// compare its measurements with. docs/report-schema.md documents the fields.

#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "pinhole/acquisition/engine/instrument.hpp"
#include "pinhole/drivers/instrument_knowledge.hpp"

namespace pinhole::acquisition {

nlohmann::json devices_json(const Instrument& instrument);

// The simulated specimen's truth, when the images are the simulator's; empty
// when a real camera took them (its images are not of that specimen, even when
// the stage or the light path is simulated). With `at_s`, as the specimen is at
// that time of the instrument's clock (one that changes: a time-lapse's).
std::vector<drivers::GroundTruth> image_truth(const Instrument& instrument,
                                              std::optional<double> at_s = std::nullopt);

}  // namespace pinhole::acquisition
