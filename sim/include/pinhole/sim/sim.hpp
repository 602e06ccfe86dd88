#pragma once
// The simulated confocal as a driver family: register it, then build devices
// from a hardware profile whose `driver:` is "sim" (see config/hardware/sim.yaml).

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "pinhole/drivers/registry.hpp"
#include "pinhole/sim/sim_world.hpp"
#include "pinhole/sim/truth.hpp"

namespace pinhole::sim {

// Registers driver name "sim" for stage, detector and light path. The sim devices
// of one instrument share one SimWorld (specimen, optics, clock, stage truth,
// bleaching state) created on first use from the profile's top-level
// `simulation:` section and stored in the DeviceContext under "sim.world"; the
// first sim device also calls context.set_clock(world clock) so the engine's
// waits run on simulated time.
void register_drivers(drivers::Registry& registry);

// The world the sim devices built in `context` share (created from the profile on
// first call), and the one already built, or nullptr.
std::shared_ptr<SimWorld> world_of(drivers::DeviceContext& context);
std::shared_ptr<SimWorld> find_world(drivers::DeviceContext& context);

// Ground truth of the specimen the sim devices built in `context` share; empty
// when no sim device was built.
std::vector<TruthRecord> ground_truth(drivers::DeviceContext& context);

// The Gaussian PSF's standard deviations (x, y, z) in µm of stage coordinates that
// the simulated instrument in `context` images a dye with, for blur-aware
// measurement; empty when no sim device was built.
std::optional<std::array<double, 3>> psf_sigma_um(drivers::DeviceContext& context,
                                                  double excitation_nm, double emission_nm);

}  // namespace pinhole::sim
