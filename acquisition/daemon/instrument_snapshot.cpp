#include "instrument_snapshot.hpp"

#include <string>

#include "pinhole/drivers/instrument_knowledge.hpp"

namespace pinhole::acquisition::daemon {

nlohmann::json truth_json(const Instrument& instrument) {
  nlohmann::json out = nlohmann::json::array();
  if (!instrument.context) return out;
  for (const drivers::GroundTruth& t : instrument.context->knowledge().ground_truth()) {
    out.push_back({{"object", t.object},
                   {"compartment", t.compartment},
                   {"dye", t.dye},
                   {"volume_um3", t.volume_um3},
                   {"area_um2", t.area_um2}});
  }
  return out;
}

nlohmann::json device_snapshot(Instrument& instrument) {
  nlohmann::json devices = nlohmann::json::array();
  if (instrument.stage) {
    const auto limits = instrument.stage->limits();
    devices.push_back({{"role", "stage"},
                       {"name", instrument.stage->name()},
                       {"driver", instrument.stage->driver()},
                       {"properties", {{"travel_um", {limits.min_um, limits.max_um}}}}});
  }
  if (instrument.detector) {
    const auto s = instrument.detector->settings();
    devices.push_back(
        {{"role", "detector"},
         {"name", instrument.detector->name()},
         {"driver", instrument.detector->driver()},
         {"properties",
          {{"roi",
            {{"x", s.roi.x}, {"y", s.roi.y}, {"width", s.roi.width}, {"height", s.roi.height}}},
           {"format", std::string(drivers::to_string(s.format))},
           {"pixel_um", instrument.pixel_um}}}});
  }
  if (instrument.light_path) {
    devices.push_back(
        {{"role", "light_path"},
         {"name", instrument.light_path->name()},
         {"driver", instrument.light_path->driver()},
         {"properties", {{"laser_lines_nm", instrument.light_path->laser_lines_nm()}}}});
  }
  return devices;
}

}  // namespace pinhole::acquisition::daemon
