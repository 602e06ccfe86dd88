#pragma once
// The measurement report: one JSON schema shared by `pinhole scan` (NAME.report.json
// beside the stack) and `pinhole measure --json`. docs/report-schema.md documents it.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pinhole/processing/dividing_cubes.hpp"
#include "pinhole/processing/local_operator.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/drivers/instrument_knowledge.hpp"

namespace pinhole::acquisition {

inline constexpr const char* kReportSchema = "pinhole.report/1";

struct StackDescription {
  std::filesystem::path path;
  int size_x = 0, size_y = 0, size_z = 0;
  std::array<double, 3> voxel_um{};
  std::vector<std::string> channels;
  // Where the stack's pixel (0, 0) lies in the instrument's frame (an ROI's corner):
  // truth comes in that frame and is reported, like everything else, in the stack's.
  std::array<double, 3> origin_um{};
};

// One measured channel: its name, dye (for matching ground truth) and result.
struct ChannelMeasurement {
  std::string channel;
  std::string dye;
  processing::MeasureSettings settings;
  processing::MeasurementResult result;
  // Set when the channel was measured with dividing cubes instead of
  // marching cubes; `settings` then gives the iso mode, min_object_um3 and
  // axial_scale only.
  std::optional<processing::DividingCubesSettings> dividing_cubes{};
  // Where each setting came from ({"iso": "stack", ...}): the report's
  // settings.settings_source; not written when empty.
  nlohmann::json settings_source = nlohmann::json::object();
  // Applied to every slice before the measurer (processing/local_operator.hpp).
  std::optional<processing::LocalOperator> local_operator{};
};

// The schema's common part: stack, settings, objects, and when truth is given,
// truth, error_pct and unmatched (objects matched as in truth_matching.hpp). The scan report adds its `scan` section on top.
nlohmann::json measurement_report(const StackDescription& stack,
                                  const std::vector<ChannelMeasurement>& channels,
                                  const std::vector<drivers::GroundTruth>& truth);

nlohmann::json object_json(const std::string& channel, const processing::ObjectMeasurement& o);

double error_pct(double measured, double truth);

}  // namespace pinhole::acquisition
