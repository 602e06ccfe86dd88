#include "pinhole/sim/sim.hpp"

#include "pinhole/sim/sim_devices.hpp"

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
