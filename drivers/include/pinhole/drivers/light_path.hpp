#pragma once
// Excitation and emission selection: laser line and power, emission band.

#include <ostream>
#include <string>
#include <vector>

#include "pinhole/drivers/device_identity.hpp"

namespace pinhole::drivers {

struct LightPathSettings {
  double laser_line_nm = 488.0;
  double laser_power_pct = 10.0;  // 0..100 of the line's maximum
  double emission_min_nm = 500.0;
  double emission_max_nm = 550.0;
  bool operator==(const LightPathSettings&) const = default;
};
std::ostream& operator<<(std::ostream& os, const LightPathSettings& settings);

class LightPath {
 public:
  virtual ~LightPath() = default;

  virtual std::string name() const = 0;
  virtual std::string driver() const = 0;
  // Empty fields where the device does not say (and for simulated devices).
  virtual DeviceIdentity identity() const { return {}; }

  virtual std::vector<double> laser_lines_nm() const = 0;
  // Throws DeviceError for a line the instrument does not have or a power outside 0..100.
  virtual void configure(const LightPathSettings& settings) = 0;
  virtual LightPathSettings settings() const = 0;
};

}  // namespace pinhole::drivers
