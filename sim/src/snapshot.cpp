#include "pinhole/sim/snapshot.hpp"

#include <chrono>

#include "pinhole/drivers/device_error.hpp"
#include "pinhole/sim/sim.hpp"

namespace pinhole::sim {

SimInstrument::SimInstrument(const drivers::ConfigNode& profile)
    : context_(std::make_unique<drivers::DeviceContext>(profile)) {
  drivers::Registry registry;
  register_drivers(registry);
  stage_ = registry.make_stage(profile.child("stage"), *context_);
  detector_ = registry.make_detector(profile.child("detector"), *context_);
  light_path_ = registry.make_light_path(profile.child("light_path"), *context_);
  world_ = find_world(*context_);
}

drivers::Frame SimInstrument::frame_at(double z_um, const drivers::LightPathSettings& light,
                                       const drivers::DetectorSettings& settings) {
  stage_->move_to(z_um);
  auto clock = context_->clock();
  // A stalled stage never settles; give up after a simulated minute like an engine would.
  const double deadline = clock->now_s() + 60.0;
  while (stage_->is_moving()) {
    if (clock->now_s() > deadline) {
      throw drivers::TimeoutError(stage_->name(), "move_to", "did not settle within 60 s");
    }
    clock->sleep_for_s(0.001);
  }
  light_path_->configure(light);
  detector_->configure(settings);
  detector_->start();
  detector_->trigger();
  const auto frame_ms = static_cast<long long>(
      1e3 * dynamic_cast<SimDetector&>(*detector_).model().frame_time_s(settings)) + 1000;
  drivers::Frame frame = detector_->grab(std::chrono::milliseconds(frame_ms));
  detector_->stop();
  return frame;
}

std::vector<float> SimInstrument::expected_photons_at(double z_um,
                                                      const drivers::LightPathSettings& light,
                                                      const drivers::DetectorSettings& settings) const {
  const auto& model = dynamic_cast<const SimDetector&>(*detector_).model();
  return world_->renderer().render(world_->focus_true_z_um(z_um), light, settings.roi,
                                   model.dwell_us(settings), model.params().photons_per_us, {});
}

}  // namespace pinhole::sim
