#pragma once
// The one exception a driver throws: it names the device, the command and the reply.

#include <stdexcept>
#include <string>

namespace pinhole::drivers {

class DeviceError : public std::runtime_error {
 public:
  DeviceError(std::string device, std::string command, std::string reply);

  const std::string& device() const { return device_; }
  const std::string& command() const { return command_; }
  const std::string& reply() const { return reply_; }

 private:
  std::string device_;
  std::string command_;
  std::string reply_;
};

// A grab that saw no frame within its timeout. Separate so retry policies can tell it apart.
class TimeoutError : public DeviceError {
 public:
  using DeviceError::DeviceError;
};

}  // namespace pinhole::drivers
