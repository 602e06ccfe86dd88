#pragma once
// What a plan needs to know of the instrument it will run on: its laser lines,
// the stage's travel, the emission range its filters pass, the detector's gain
// range and field, and whether the detector images a simulated specimen. Read
// from the opened devices, or from a hardware profile without opening anything
// real (simulated devices are built, since they touch nothing).

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pinhole/acquisition/engine/instrument.hpp"
#include "pinhole/drivers/stage.hpp"

namespace pinhole::acquisition {

struct InstrumentTraits {
  std::string profile;  // the hardware profile, for messages
  std::string name;
  std::vector<double> laser_lines_nm;                      // empty: the light path does not say
  std::optional<drivers::TravelLimits> travel;             // the stage's
  std::optional<std::array<double, 2>> emission_range_nm;  // what the emission filters can pass
  std::optional<std::array<double, 2>> gain_range;         // the detector's (PMT voltage)
  std::optional<std::array<std::uint32_t, 2>> field_px;    // width, height the ROI must fit in
  // A point-scanning detector (a PMT) dwells on each pixel and has no exposure
  // time: its dwell when the plan gives none.
  std::optional<double> point_scanner_default_dwell_us;
  // The detector images the simulator's specimen: the profile's `simulation.specimen`
  // unless the plan names its own.
  bool images_simulated_specimen = false;
  std::string profile_specimen;
};

InstrumentTraits traits_of(const Instrument& instrument);
// Throws drivers::ConfigError for a profile that cannot be read.
InstrumentTraits traits_of_profile(const std::filesystem::path& profile);

}  // namespace pinhole::acquisition
