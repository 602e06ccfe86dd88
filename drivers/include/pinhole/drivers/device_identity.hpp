#pragma once
// Which device it is, as the device itself reports it when opened: for the scan
// report, so a stack can be traced to the camera and stage that made it.

#include <ostream>
#include <string>

namespace pinhole::drivers {

struct DeviceIdentity {
  std::string vendor;
  std::string model;
  std::string serial;
  std::string firmware;
  std::string connection;  // where it was found: address, bus info, USB bus/port
  bool operator==(const DeviceIdentity&) const = default;
};
std::ostream& operator<<(std::ostream& os, const DeviceIdentity& identity);

}  // namespace pinhole::drivers
