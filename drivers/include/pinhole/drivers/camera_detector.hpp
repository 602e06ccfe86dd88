#pragma once
// What the area-camera drivers (aravis, v4l2) share: the profile's name, the
// settings of the last configure(), the identity read when the camera was
// opened, and the frame counters every camera keeps. Each driver adds its own.

#include <cstdint>
#include <string>

#include "pinhole/drivers/detector.hpp"

namespace pinhole::drivers {

// Frames of the current acquisition (since start()) that every camera counts.
struct CameraFrameCounters {
  std::uint64_t delivered = 0;      // frames returned by grab()
  std::uint64_t stale = 0;          // captured before the slice's trigger(): dropped
  std::uint64_t grab_timeouts = 0;  // grab() calls that got no frame in time
};

class CameraDetector : public Detector {
 public:
  std::string name() const override { return name_; }
  DetectorSettings settings() const override { return settings_; }
  DeviceIdentity identity() const override { return identity_; }
  // Every acquisition since the camera was opened, the current one included.
  DetectorCounters counters() const override;

 protected:
  explicit CameraDetector(std::string name) : name_(std::move(name)) {}
  // A DeviceError naming this camera.
  [[noreturn]] void fail(const std::string& command, const std::string& reply) const;
  // This camera as every frame it delivers names it (FrameMeta::detector).
  FrameDevice frame_device() const { return {driver(), name_, identity_, detector_type()}; }
  // The driver's counters of the current acquisition, by report name.
  virtual DetectorCounters acquisition_counters() const = 0;
  // Bracket every acquisition: start() calls open_acquisition() when it has
  // reset its counters, stop() calls close_acquisition() to keep them.
  void open_acquisition() { acquiring_ = true; }
  void close_acquisition();

  std::string name_;
  DetectorSettings settings_;
  bool configured_ = false;
  DeviceIdentity identity_;

 private:
  DetectorCounters finished_;  // acquisitions that ended
  bool acquiring_ = false;
};

// Adds every count of `more` into `into`.
void add_counters(DetectorCounters& into, const DetectorCounters& more);

}  // namespace pinhole::drivers
