#include "pinhole/drivers/device_error.hpp"

#include <fmt/format.h>

namespace pinhole::drivers {

DeviceError::DeviceError(std::string device, std::string command, std::string reply)
    : std::runtime_error(fmt::format("{}: {} failed: {}", device, command, reply)),
      device_(std::move(device)),
      command_(std::move(command)),
      reply_(std::move(reply)) {}

}  // namespace pinhole::drivers
