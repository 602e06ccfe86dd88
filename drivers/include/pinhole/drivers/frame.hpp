#pragma once
// A frame is one image from a detector plus everything needed to place it in a stack.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "pinhole/drivers/device_identity.hpp"

namespace pinhole::drivers {

enum class PixelFormat { Mono8, Mono16 };

std::size_t bytes_per_pixel(PixelFormat format);
std::string_view to_string(PixelFormat format);
std::ostream& operator<<(std::ostream& os, PixelFormat format);

// Region of interest on the sensor or scan field, in pixels.
struct Roi {
  std::uint32_t x = 0;
  std::uint32_t y = 0;
  std::uint32_t width = 512;
  std::uint32_t height = 512;
  bool operator==(const Roi&) const = default;
};
std::ostream& operator<<(std::ostream& os, const Roi& roi);

// A device that took part in a frame: its registry driver, its name in the
// hardware profile, and what it said of itself when it was opened (empty
// fields where it does not say, e.g. simulated devices).
struct FrameDevice {
  std::string driver;  // empty: not recorded
  std::string name;
  DeviceIdentity identity;
  std::string type;  // a detector's OME DetectorType (Detector::detector_type()), empty: unknown
  bool empty() const { return driver.empty(); }
  bool operator==(const FrameDevice&) const = default;
};

// The objective lens a frame was imaged through, as the hardware profile's
// `objective` section describes it (empty strings, 0: not stated).
struct FrameObjective {
  std::string manufacturer;
  std::string model;
  std::string serial;
  double magnification = 0.0;  // nominal, e.g. 60
  double na = 0.0;             // numerical aperture
  std::string immersion;       // OME Immersion: Oil, Water, WaterDipping, Air, Multi, Glycerol, Other
  std::string correction;      // OME Correction: PlanApo, PlanFluor, Apo, ...
  bool operator==(const FrameObjective&) const = default;
};

// What the acquisition knew when the frame was taken. The detector fills
// `sequence`, `detector_time_s` and (the camera drivers) `detector`; the
// engine fills the rest, and `detector` for drivers that leave it empty.
struct FrameMeta {
  std::uint64_t sequence = 0;     // detector frame counter
  std::string channel;            // channel name from the plan
  int channel_index = 0;
  int pass = 0;                   // 0-based pass number
  int pass_slice = 0;             // index within its pass
  int grid_index = 0;             // index in the merged z grid (0 = lowest z)
  double z_commanded_um = 0.0;
  double z_readback_um = 0.0;     // stage read-back when the exposure started
  double exposure_us = 0.0;
  double gain = 0.0;
  double offset = 0.0;
  double laser_line_nm = 0.0;
  double laser_power_pct = 0.0;
  double detector_time_s = 0.0;   // detector clock at the end of the exposure
  double scan_time_s = 0.0;       // instrument clock since scan start
  FrameDevice detector;           // the camera or PMT that took it
  FrameDevice stage;              // the focus drive whose read-back z_readback_um is
  std::optional<FrameObjective> objective;  // when the hardware profile describes it
};
std::ostream& operator<<(std::ostream& os, const FrameMeta& meta);

struct Frame {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  PixelFormat format = PixelFormat::Mono8;
  std::vector<std::uint8_t> pixels;  // row-major, tightly packed, native-endian for Mono16
  FrameMeta meta;

  std::size_t expected_bytes() const {
    return std::size_t{width} * height * bytes_per_pixel(format);
  }
  // Pixel value widened to 16 bits; no bounds check.
  std::uint16_t value(std::uint32_t x, std::uint32_t y) const;
};

}  // namespace pinhole::drivers
