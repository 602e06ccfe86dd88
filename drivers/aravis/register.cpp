#include "pinhole/drivers/aravis/aravis.hpp"

#include "pinhole/drivers/aravis/aravis_detector.hpp"

namespace pinhole::drivers::aravis {

void register_drivers(Registry& registry) {
  registry.add_detector(
      "aravis",
      [](const ConfigNode& section, DeviceContext&) -> std::unique_ptr<Detector> {
        return std::make_unique<AravisDetector>(AravisConfig::from_config(section));
      },
      [](const ConfigNode& section) { AravisConfig::from_config(section); });
}

}  // namespace pinhole::drivers::aravis
