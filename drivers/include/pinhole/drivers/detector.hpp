#pragma once
// An area camera or a point-scanning detector (PMT) that delivers whole frames.

#include <chrono>
#include <cstdint>
#include <map>
#include <ostream>
#include <string>

#include "pinhole/drivers/device_identity.hpp"
#include "pinhole/drivers/frame.hpp"

namespace pinhole::drivers {

enum class TriggerMode { FreeRun, Software };
std::ostream& operator<<(std::ostream& os, TriggerMode mode);

struct DetectorSettings {
  Roi roi;
  PixelFormat format = PixelFormat::Mono8;
  // Cameras expose for exposure_us; point scanners dwell pixel_dwell_us on each pixel
  // (0 = not a point scanner or driver default).
  double exposure_us = 10000.0;
  double pixel_dwell_us = 0.0;
  // Driver-specific scale: camera gain in dB or raw, PMT voltage-like setting.
  double gain = 0.0;
  double offset = 0.0;  // added to every pixel, in ADC units
  TriggerMode trigger = TriggerMode::Software;
  bool operator==(const DetectorSettings&) const = default;
};
std::ostream& operator<<(std::ostream& os, const DetectorSettings& settings);

// What a detector counted since it was opened, for the scan report.
struct DetectorCounters {
  std::map<std::string, std::uint64_t> frames;  // delivered, and each reason a frame was dropped
  std::map<std::string, std::uint64_t> stream;  // the transport's own statistics, where it keeps any
};

class Detector {
 public:
  virtual ~Detector() = default;

  virtual std::string name() const = 0;
  virtual std::string driver() const = 0;

  // Valid while stopped; throws DeviceError when a value is not supported.
  virtual void configure(const DetectorSettings& settings) = 0;
  virtual DetectorSettings settings() const = 0;

  virtual void start() = 0;
  // Starts one exposure when the trigger mode is Software; ignored in FreeRun.
  virtual void trigger() = 0;
  // Next complete frame of exactly the configured size; TimeoutError when none arrives.
  virtual Frame grab(std::chrono::milliseconds timeout) = 0;
  virtual void stop() = 0;

  // Empty fields where the device does not say (and for simulated devices).
  virtual DeviceIdentity identity() const { return {}; }
  // Empty for drivers that count nothing.
  virtual DetectorCounters counters() const { return {}; }
  // What kind of detector it is, as OME's DetectorType names it (PMT, CCD,
  // CMOS, ...); empty when the driver cannot tell.
  virtual std::string detector_type() const { return {}; }
};

}  // namespace pinhole::drivers
