#include "pinhole/drivers/camera_detector.hpp"

#include "pinhole/drivers/device_error.hpp"

namespace pinhole::drivers {

void add_counters(DetectorCounters& into, const DetectorCounters& more) {
  for (const auto& [name, n] : more.frames) into.frames[name] += n;
  for (const auto& [name, n] : more.stream) into.stream[name] += n;
}

void CameraDetector::fail(const std::string& command, const std::string& reply) const {
  throw DeviceError(name_, command, reply);
}

DetectorCounters CameraDetector::counters() const {
  DetectorCounters all = finished_;
  if (acquiring_) add_counters(all, acquisition_counters());
  return all;
}

void CameraDetector::close_acquisition() {
  if (acquiring_) add_counters(finished_, acquisition_counters());
  acquiring_ = false;
}

}  // namespace pinhole::drivers
