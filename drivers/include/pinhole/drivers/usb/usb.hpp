#pragma once
// The USB motion-controller driver family: `thorlabs-apt` stages.

#include <string>
#include <vector>

#include "pinhole/drivers/registry.hpp"

namespace pinhole::drivers::usb {

void register_drivers(Registry& registry);

// Attached APT controllers (FTDI 0403:faf0), for `pinhole devices`.
struct AptControllerListing {
  std::string serial;
  std::string product;
  int bus = 0;
  int address = 0;
  std::string error;  // why it could not be opened, if it could not
};
std::vector<AptControllerListing> list_apt_controllers();

}  // namespace pinhole::drivers::usb
