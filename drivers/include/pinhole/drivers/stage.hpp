#pragma once
// A focus (z) stage: the only axis pinhole drives.

#include <ostream>
#include <string>

#include "pinhole/drivers/device_identity.hpp"

namespace pinhole::drivers {

struct TravelLimits {
  double min_um = 0.0;
  double max_um = 0.0;
  bool contains(double z_um) const { return z_um >= min_um && z_um <= max_um; }
};
std::ostream& operator<<(std::ostream& os, const TravelLimits& limits);

class Stage {
 public:
  virtual ~Stage() = default;

  virtual std::string name() const = 0;    // as in the hardware profile
  virtual std::string driver() const = 0;  // registry name, e.g. "sim"
  // Empty fields where the device does not say (and for simulated devices).
  virtual DeviceIdentity identity() const { return {}; }

  virtual TravelLimits limits() const = 0;
  virtual void home() = 0;
  // Starts a move and returns; the target must be inside limits() (DeviceError otherwise).
  virtual void move_to(double z_um) = 0;
  virtual bool is_moving() = 0;
  // Encoder (or sensor) read-back, not the commanded target.
  virtual double position_um() = 0;
  virtual void stop() = 0;
};

}  // namespace pinhole::drivers
