#pragma once
// What the sim devices of one instrument share: the specimen and its bleaching
// state, the optics, the simulated clock, the stage's true position, the light
// path's current settings and the fault plan. Built from a hardware profile's
// top-level `simulation:` section.

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/dye.hpp"
#include "pinhole/drivers/light_path.hpp"
#include "pinhole/sim/faults.hpp"
#include "pinhole/sim/plane_renderer.hpp"
#include "pinhole/sim/sim_clock.hpp"
#include "pinhole/sim/specimen.hpp"
#include "pinhole/sim/stage_model.hpp"
#include "pinhole/sim/truth.hpp"

namespace pinhole::sim {

struct SimulationParams {
  std::uint64_t seed = 1998;
  bool realtime = false;
  Optics optics;
  std::uint32_t field_width_px = 512;
  std::uint32_t field_height_px = 512;
};

class SimWorld {
 public:
  // Reads `simulation:` of a hardware profile (paths relative to the profile's folder).
  static std::shared_ptr<SimWorld> from_profile(const drivers::ConfigNode& profile);
  static std::shared_ptr<SimWorld> from_config(const drivers::ConfigNode& simulation);
  SimWorld(const SimulationParams& params, drivers::DyeLibrary dyes, Specimen specimen,
           FaultPlan faults);

  const SimulationParams& params() const { return params_; }
  const std::shared_ptr<SimClock>& clock() const { return clock_; }
  const Specimen& specimen() const { return specimen_; }
  const drivers::DyeLibrary& dyes() const { return dyes_; }
  const FaultPlan& faults() const { return faults_; }
  // The renderer and truth of the specimen as it is at the clock's start.
  const PlaneRenderer& renderer() const { return renderer_; }
  const std::vector<TruthRecord>& truth() const { return truth_; }
  // Those of the specimen as it is at time t (time_course.hpp): the renderer
  // of the time step t falls in, the truth at t itself. A specimen that does
  // not change gives the ones above.
  std::shared_ptr<const PlaneRenderer> renderer_at(double t_s) const;
  std::vector<TruthRecord> truth_at(double t_s) const;

  void set_light(const drivers::LightPathSettings& light);
  drivers::LightPathSettings light() const;

  // The sim stage registers its model; without one the focus stays at stage z = 0.
  void attach_stage(std::shared_ptr<StageModel> stage);
  double stage_true_position_um(double t_s) const;
  // Focal plane depth in true sample coordinates for a stage position.
  double focus_true_z_um(double stage_z_um) const {
    return params_.optics.objective.true_z_um(stage_z_um);
  }

  // Bleaching: each frame's exposure multiplies every dye by exp(-rate * dose).
  void expose(const drivers::LightPathSettings& light, double dwell_us);
  std::map<std::string, double> remaining() const;

  // Which occurrence (0, 1, ...) of this exposure key this is: repeated identical
  // exposures get fresh noise while a plane's noise stays independent of order.
  std::uint64_t next_occurrence(std::uint64_t exposure_key);

 private:
  SimulationParams params_;
  std::shared_ptr<SimClock> clock_;
  drivers::DyeLibrary dyes_;
  Specimen specimen_;
  FaultPlan faults_;
  PlaneRenderer renderer_;
  // truth_at's starting point: it only scales and moves them.
  SpecimenSurfaceTruths surface_truths_;
  std::vector<TruthRecord> truth_;

  mutable std::mutex mutex_;
  drivers::LightPathSettings light_;
  std::shared_ptr<StageModel> stage_;
  std::map<std::string, double> remaining_;
  std::map<std::uint64_t, std::uint64_t> occurrences_;

  // The specimen posed for one time step and its renderer (which refers to it).
  struct PosedStep {
    long long step = 0;
    Specimen specimen;
    std::unique_ptr<PlaneRenderer> renderer;
  };
  mutable std::mutex posed_mutex_;
  mutable std::shared_ptr<const PosedStep> posed_;
};

}  // namespace pinhole::sim
