#include "pinhole/sim/sim.hpp"

#include "pinhole/sim/sim_devices.hpp"

#include <cmath>

#include "pinhole/sim/optics.hpp"

namespace pinhole::sim {

namespace {
// Stored under "sim.world" so that asking for the truth before any device exists
// does not build (or fail to build) a world.
struct WorldSlot {
  std::shared_ptr<SimWorld> world;
};

std::shared_ptr<WorldSlot> slot_of(drivers::DeviceContext& context) {
  return context.shared<WorldSlot>("sim.world", [] { return std::make_shared<WorldSlot>(); });
}
}  // namespace

std::shared_ptr<SimWorld> find_world(drivers::DeviceContext& context) { return slot_of(context)->world; }

std::shared_ptr<SimWorld> world_of(drivers::DeviceContext& context) {
  auto slot = slot_of(context);
  if (!slot->world) {
    slot->world = SimWorld::from_profile(context.profile());
    context.set_clock(slot->world->clock());
  }
  return slot->world;
}

void register_drivers(drivers::Registry& registry) {
  registry.add_stage("sim", [](const drivers::ConfigNode& section, drivers::DeviceContext& context)
                                -> std::unique_ptr<drivers::Stage> {
    return SimStage::from_config(section, world_of(context));
  });
  registry.add_detector("sim", [](const drivers::ConfigNode& section, drivers::DeviceContext& context)
                                   -> std::unique_ptr<drivers::Detector> {
    return SimDetector::from_config(section, world_of(context));
  });
  registry.add_light_path("sim", [](const drivers::ConfigNode& section, drivers::DeviceContext& context)
                                     -> std::unique_ptr<drivers::LightPath> {
    return SimLightPath::from_config(section, world_of(context));
  });
}

std::vector<TruthRecord> ground_truth(drivers::DeviceContext& context) {
  auto world = find_world(context);
  return world ? world->truth() : std::vector<TruthRecord>{};
}

}  // namespace pinhole::sim

namespace pinhole::sim {

std::optional<std::array<double, 3>> psf_sigma_um(drivers::DeviceContext& context,
                                                  double excitation_nm, double emission_nm) {
  auto world = find_world(context);
  if (!world) return std::nullopt;
  const Optics& optics = world->params().optics;
  const PsfWidths widths = psf_widths(optics.objective, optics.pinhole_au, excitation_nm, emission_nm);
  const double fwhm_per_sigma = 2.0 * std::sqrt(2.0 * std::log(2.0));
  const double lateral = widths.lateral_fwhm_um / fwhm_per_sigma;
  return std::array<double, 3>{lateral, lateral, widths.axial_fwhm_um / fwhm_per_sigma};
}

}  // namespace pinhole::sim
