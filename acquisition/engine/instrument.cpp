#include "pinhole/acquisition/engine/instrument.hpp"

#include "pinhole/sim/register.hpp"

namespace pinhole::acquisition {

drivers::Registry default_registry() {
  drivers::Registry registry;
  sim::register_drivers(registry);
  return registry;
}

Instrument::~Instrument() {
  // Devices first: they may still talk to shared state in the context.
  light_path.reset();
  detector.reset();
  stage.reset();
}

Instrument open_instrument(const std::filesystem::path& profile,
                           const drivers::Registry& registry) {
  const drivers::ConfigNode root = drivers::ConfigNode::load_file(profile);
  root.allow_only(
      {"name", "description", "pixel_um", "simulation", "stage", "detector", "light_path"});
  Instrument instrument;
  instrument.name = root.string("name");
  instrument.description = root.string_or("description", "");
  instrument.profile = profile;
  instrument.pixel_um = root.number_in("pixel_um", 0.001, 1000.0);
  instrument.context = std::make_unique<drivers::DeviceContext>(root);
  instrument.stage = registry.make_stage(root.child("stage"), *instrument.context);
  instrument.detector = registry.make_detector(root.child("detector"), *instrument.context);
  instrument.light_path = registry.make_light_path(root.child("light_path"), *instrument.context);
  instrument.clock = instrument.context->clock();
  return instrument;
}

}  // namespace pinhole::acquisition
