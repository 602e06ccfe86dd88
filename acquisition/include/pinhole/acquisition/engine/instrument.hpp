#pragma once
// An instrument: the devices a hardware profile names, built through the registry.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "pinhole/drivers/registry.hpp"

namespace pinhole::acquisition {

struct ScanPlan;

// Every driver pinhole ships: the simulator now, the real drivers as they land.
drivers::Registry default_registry();

// Checks a specimen file (the simulator's `objects:`) against a dye library,
// throwing ConfigError at the first mistake; here, beside the registry, as
// the driver families are known nowhere else in acquisition.
void check_specimen(const drivers::ConfigNode& root, const std::filesystem::path& dye_library);

struct Instrument {
  std::string name;
  std::string description;
  std::filesystem::path profile;
  // Calibrated pixel size in the sample plane (sensor pixel / magnification, or scan step).
  double pixel_um = 0.0;
  // The profile's `objective` section, for the stack's OME Instrument; none when absent.
  std::optional<drivers::FrameObjective> objective;
  // Declared first so it outlives the devices built from it.
  std::unique_ptr<drivers::DeviceContext> context;
  std::unique_ptr<drivers::Stage> stage;
  std::unique_ptr<drivers::Detector> detector;
  std::unique_ptr<drivers::LightPath> light_path;
  std::shared_ptr<drivers::Clock> clock;

  Instrument() = default;
  Instrument(Instrument&&) = default;
  Instrument& operator=(Instrument&&) = default;
  ~Instrument();
};

// The profile's optional `objective` section:
//   objective: {manufacturer: Nikon, model: "CFI Plan Apo 60x", serial: "", magnification: 60,
//               na: 1.4, immersion: oil, correction: PlanApo}
// every key optional; on a simulated rig `na` must equal simulation.objective.na.
std::optional<drivers::FrameObjective> objective_of(const drivers::ConfigNode& profile_root);

// The sample-plane pixel size a profile states (top-level `pixel_um`, or the simulator's).
double calibrated_pixel_um(const drivers::ConfigNode& profile_root);

// Reads config/hardware/*.yaml and builds its devices. Throws drivers::ConfigError
// for a bad profile and drivers::DeviceError when a device does not answer.
Instrument open_instrument(const std::filesystem::path& profile, const drivers::Registry& registry);
// The instrument a plan runs on: its hardware profile, with the plan's simulated
// specimen (if any) in place of the profile's.
Instrument open_instrument_for(const ScanPlan& plan, const drivers::Registry& registry);

// The same from an already loaded (possibly overridden) profile.
Instrument open_instrument(const drivers::ConfigNode& root, const std::filesystem::path& profile,
                           const drivers::Registry& registry);

}  // namespace pinhole::acquisition
