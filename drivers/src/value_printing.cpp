// operator<< for the drivers' value types, so logs and test failures read well.
#include <fmt/format.h>

#include "pinhole/drivers/detector.hpp"
#include "pinhole/drivers/frame.hpp"
#include "pinhole/drivers/light_path.hpp"
#include "pinhole/drivers/stage.hpp"

namespace pinhole::drivers {

std::ostream& operator<<(std::ostream& os, PixelFormat format) { return os << to_string(format); }

std::ostream& operator<<(std::ostream& os, const Roi& roi) {
  return os << fmt::format("{}x{}+{}+{}", roi.width, roi.height, roi.x, roi.y);
}

std::ostream& operator<<(std::ostream& os, const FrameMeta& m) {
  return os << fmt::format(
             "frame #{} channel={} pass={} slice={} grid={} z_cmd={:.4f}um z_rb={:.4f}um t={:.6f}s",
             m.sequence, m.channel, m.pass, m.pass_slice, m.grid_index, m.z_commanded_um,
             m.z_readback_um, m.scan_time_s);
}

std::ostream& operator<<(std::ostream& os, TriggerMode mode) {
  return os << (mode == TriggerMode::Software ? "software" : "free-run");
}

std::ostream& operator<<(std::ostream& os, const DetectorSettings& s) {
  os << "roi=" << s.roi << " format=" << s.format << " trigger=" << s.trigger;
  return os << fmt::format(" exposure={}us dwell={}us gain={} offset={}", s.exposure_us,
                           s.pixel_dwell_us, s.gain, s.offset);
}

std::ostream& operator<<(std::ostream& os, const LightPathSettings& s) {
  return os << fmt::format("laser={}nm power={}% emission={}-{}nm", s.laser_line_nm,
                           s.laser_power_pct, s.emission_min_nm, s.emission_max_nm);
}

std::ostream& operator<<(std::ostream& os, const DeviceIdentity& d) {
  return os << fmt::format("vendor='{}' model='{}' serial='{}' firmware='{}' at '{}'", d.vendor, d.model, d.serial,
                           d.firmware, d.connection);
}

std::ostream& operator<<(std::ostream& os, const TravelLimits& l) {
  return os << fmt::format("[{}, {}] um", l.min_um, l.max_um);
}

}  // namespace pinhole::drivers
