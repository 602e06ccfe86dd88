#include "pinhole/drivers/usb/usb.hpp"

#include "pinhole/drivers/usb/apt_stage.hpp"
#include "pinhole/drivers/usb/ftdi.hpp"

namespace pinhole::drivers::usb {

void register_drivers(Registry& registry) {
  registry.add_stage(
      "thorlabs-apt",
      [](const ConfigNode& section, DeviceContext&) -> std::unique_ptr<Stage> {
        return std::make_unique<AptStage>(AptStageConfig::from_config(section));
      },
      [](const ConfigNode& section) { AptStageConfig::from_config(section); });
}

std::vector<AptControllerListing> list_apt_controllers() {
  std::vector<AptControllerListing> out;
  for (const UsbDeviceInfo& d : find_usb_devices(0x0403, 0xfaf0)) {
    out.push_back({d.serial, d.product, d.bus, d.address, d.error});
  }
  return out;
}

}  // namespace pinhole::drivers::usb
