#pragma once
// Rendering without a scan, for tools such as `pinhole simulate`: build the sim
// instrument of a hardware profile and take frames at chosen planes and channel
// settings, exactly as a scan's frames would be taken (stage settling on the
// simulated clock, bleaching, noise, faults).

#include <memory>
#include <vector>

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/frame.hpp"
#include "pinhole/drivers/registry.hpp"
#include "pinhole/sim/sim_devices.hpp"
#include "pinhole/sim/truth.hpp"

namespace pinhole::sim {

class SimInstrument {
 public:
  // `profile` is a hardware profile whose stage, detector and light_path use driver "sim".
  explicit SimInstrument(const drivers::ConfigNode& profile);

  // Moves to stage z, waits until settled, configures both devices, triggers and grabs.
  drivers::Frame frame_at(double z_um, const drivers::LightPathSettings& light,
                          const drivers::DetectorSettings& detector);
  // The noise-free expected photon counts of the same plane (no bleaching applied).
  std::vector<float> expected_photons_at(double z_um, const drivers::LightPathSettings& light,
                                         const drivers::DetectorSettings& detector) const;

  const std::vector<TruthRecord>& truth() const { return world_->truth(); }
  SimWorld& world() { return *world_; }
  drivers::DeviceContext& context() { return *context_; }
  drivers::Stage& stage() { return *stage_; }
  drivers::Detector& detector() { return *detector_; }
  drivers::LightPath& light_path() { return *light_path_; }

 private:
  std::unique_ptr<drivers::DeviceContext> context_;
  std::unique_ptr<drivers::Stage> stage_;
  std::unique_ptr<drivers::Detector> detector_;
  std::unique_ptr<drivers::LightPath> light_path_;
  std::shared_ptr<SimWorld> world_;
};

}  // namespace pinhole::sim
