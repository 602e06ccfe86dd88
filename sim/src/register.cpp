#include <cmath>

#include "pinhole/sim/optics.hpp"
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

std::array<double, 3> psf_of(const SimWorld& world, double excitation_nm, double emission_nm) {
  const Optics& optics = world.params().optics;
  const PsfWidths widths =
      psf_widths(optics.objective, optics.pinhole_au, excitation_nm, emission_nm);
  const double fwhm_per_sigma = 2.0 * std::sqrt(2.0 * std::log(2.0));
  const double lateral = widths.lateral_fwhm_um / fwhm_per_sigma;
  return {lateral, lateral, widths.axial_fwhm_um / fwhm_per_sigma};
}

// What the simulated detector knows: its PSF, its specimen's truth, and
// that a new world renders the specimen unbleached.
class SimKnowledge final : public drivers::InstrumentKnowledge {
 public:
  explicit SimKnowledge(std::shared_ptr<const SimWorld> world) : world_(std::move(world)) {}
  std::optional<std::array<double, 3>> psf_sigma_um(double excitation_nm,
                                                    double emission_nm) const override {
    return psf_of(*world_, excitation_nm, emission_nm);
  }
  std::vector<drivers::GroundTruth> ground_truth() const override { return world_->truth(); }
  std::vector<drivers::GroundTruth> ground_truth_at(double t_s) const override {
    return world_->truth_at(t_s);
  }
  bool reopening_restores_the_specimen() const override { return true; }

 private:
  std::shared_ptr<const SimWorld> world_;
};
}  // namespace

std::shared_ptr<SimWorld> find_world(drivers::DeviceContext& context) {
  return slot_of(context)->world;
}

std::shared_ptr<SimWorld> world_of(drivers::DeviceContext& context) {
  auto slot = slot_of(context);
  if (!slot->world) {
    slot->world = SimWorld::from_profile(context.profile());
    context.set_clock(slot->world->clock());
  }
  return slot->world;
}

void register_drivers(drivers::Registry& registry) {
  registry.add_stage("sim",
                     [](const drivers::ConfigNode& section,
                        drivers::DeviceContext& context) -> std::unique_ptr<drivers::Stage> {
                       return SimStage::from_config(section, world_of(context));
                     });
  registry.add_detector("sim",
                        [](const drivers::ConfigNode& section,
                           drivers::DeviceContext& context) -> std::unique_ptr<drivers::Detector> {
                          // Its images are the world's: so it tells the world's PSF and truth (a
                          // camera beside a simulated light path does not).
                          auto world = world_of(context);
                          context.declare_knowledge(std::make_shared<SimKnowledge>(world));
                          return SimDetector::from_config(section, world);
                        });
  registry.add_light_path(
      "sim",
      [](const drivers::ConfigNode& section,
         drivers::DeviceContext& context) -> std::unique_ptr<drivers::LightPath> {
        return SimLightPath::from_config(section, world_of(context));
      });
}

std::vector<TruthRecord> ground_truth(drivers::DeviceContext& context) {
  auto world = find_world(context);
  return world ? world->truth() : std::vector<TruthRecord>{};
}

std::optional<std::array<double, 3>> psf_sigma_um(drivers::DeviceContext& context,
                                                  double excitation_nm, double emission_nm) {
  auto world = find_world(context);
  if (!world) return std::nullopt;
  return psf_of(*world, excitation_nm, emission_nm);
}

}  // namespace pinhole::sim
