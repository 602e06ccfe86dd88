#include "pinhole/sim/sim_world.hpp"

#include <fmt/format.h>

#include <cmath>

namespace pinhole::sim {

using drivers::ConfigNode;

std::shared_ptr<SimWorld> SimWorld::from_profile(const ConfigNode& profile) {
  return from_config(profile.child("simulation"));
}

std::shared_ptr<SimWorld> SimWorld::from_config(const ConfigNode& sim) {
  sim.allow_only({"seed", "realtime", "dyes", "specimen", "objective", "pinhole_au", "pixel_um",
                  "field_px", "faults"});
  SimulationParams p;
  const long long seed = sim.integer_or("seed", 1998);
  if (seed < 0) sim.child("seed").fail(fmt::format("must be >= 0 (got {})", seed));
  p.seed = static_cast<std::uint64_t>(seed);
  p.realtime = sim.boolean_or("realtime", false);
  const ConfigNode objective = sim.child("objective");
  objective.allow_only(
      {"na", "immersion_index", "sample_index", "coverslip_z_um", "attenuation_per_um"});
  Objective& o = p.optics.objective;
  o.na = objective.number_in("na", 0.05, 1.7);
  o.immersion_index = objective.number_in("immersion_index", 1.0, 2.0);
  o.sample_index = objective.has("sample_index") ? objective.number_in("sample_index", 1.0, 2.0)
                                                 : o.immersion_index;
  if (!(o.na < o.immersion_index)) {
    objective.child("na").fail(
        fmt::format("must be below the immersion index {} (got {})", o.immersion_index, o.na));
  }
  o.coverslip_z_um = objective.number_or("coverslip_z_um", 0.0);
  o.attenuation_per_um = objective.has("attenuation_per_um")
                             ? objective.number_in("attenuation_per_um", 0.0, 10.0)
                             : 0.0;
  p.optics.pinhole_au = sim.has("pinhole_au") ? sim.number_in("pinhole_au", 0.05, 20.0) : 1.0;
  p.optics.pixel_um = sim.has("pixel_um") ? sim.number_in("pixel_um", 0.001, 100.0) : 0.1946;
  if (auto field = sim.optional_child("field_px")) {
    const auto v = field->as_numbers();
    if (v.size() != 2 || v[0] < 1 || v[1] < 1 || v[0] > 16384 || v[1] > 16384 ||
        v[0] != std::floor(v[0]) || v[1] != std::floor(v[1])) {
      field->fail("must be [width, height], whole numbers from 1 to 16384");
    }
    p.field_width_px = static_cast<std::uint32_t>(v[0]);
    p.field_height_px = static_cast<std::uint32_t>(v[1]);
  }
  const ConfigNode dyes_node = sim.child("dyes");
  drivers::DyeLibrary dyes =
      drivers::DyeLibrary::load(dyes_node.resolve_path(dyes_node.as_string()));
  const ConfigNode specimen_node = sim.child("specimen");
  Specimen specimen = load_specimen(
      ConfigNode::load_file(specimen_node.resolve_path(specimen_node.as_string())), dyes, p.seed);
  FaultPlan faults;
  if (auto list = sim.optional_child("faults")) faults = FaultPlan::from_config(*list);
  return std::make_shared<SimWorld>(p, std::move(dyes), std::move(specimen), std::move(faults));
}

SimWorld::SimWorld(const SimulationParams& params, drivers::DyeLibrary dyes, Specimen specimen,
                   FaultPlan faults)
    : params_(params),
      clock_(std::make_shared<SimClock>(params.realtime)),
      dyes_(std::move(dyes)),
      specimen_(std::move(specimen)),
      faults_(std::move(faults)),
      renderer_(specimen_, dyes_, params_.optics),
      surface_truths_(surface_truths(specimen_)),
      truth_(specimen_truth(specimen_, specimen_, surface_truths_)) {
  for (const std::string& dye : specimen_.dyes()) remaining_[dye] = 1.0;
}

void SimWorld::set_light(const drivers::LightPathSettings& light) {
  std::lock_guard lock(mutex_);
  light_ = light;
}

drivers::LightPathSettings SimWorld::light() const {
  std::lock_guard lock(mutex_);
  return light_;
}

void SimWorld::attach_stage(std::shared_ptr<StageModel> stage) {
  std::lock_guard lock(mutex_);
  stage_ = std::move(stage);
}

double SimWorld::stage_true_position_um(double t_s) const {
  std::shared_ptr<StageModel> stage;
  {
    std::lock_guard lock(mutex_);
    stage = stage_;
  }
  return stage ? stage->true_position_um(t_s) : 0.0;
}

void SimWorld::expose(const drivers::LightPathSettings& light, double dwell_us) {
  std::lock_guard lock(mutex_);
  for (auto& [dye_name, fraction] : remaining_) {
    auto rate = specimen_.bleach_rate_per_dose.find(dye_name);
    if (rate == specimen_.bleach_rate_per_dose.end() || rate->second == 0.0) continue;
    fraction *= std::exp(-rate->second * excitation_dose(*dyes_.find(dye_name), light, dwell_us));
  }
}

std::shared_ptr<const PlaneRenderer> SimWorld::renderer_at(double t_s) const {
  const TimeCourse& course = specimen_.time_course;
  if (!course.changes())
    return {std::shared_ptr<const PlaneRenderer>{}, &renderer_};  // aliasing: not owned
  const auto step = static_cast<long long>(std::floor(t_s / course.time_step_s));
  std::lock_guard lock(posed_mutex_);
  if (!posed_ || posed_->step != step) {
    auto posed = std::make_shared<PosedStep>();
    posed->step = step;
    posed->specimen = posed_at(specimen_, (static_cast<double>(step) + 0.5) * course.time_step_s);
    posed->renderer = std::make_unique<PlaneRenderer>(posed->specimen, dyes_, params_.optics);
    posed_ = posed;
  }
  return {posed_, posed_->renderer.get()};
}

std::vector<TruthRecord> SimWorld::truth_at(double t_s) const {
  if (!specimen_.time_course.changes()) return truth_;
  return specimen_truth(posed_at(specimen_, t_s), specimen_, surface_truths_);
}

std::map<std::string, double> SimWorld::remaining() const {
  std::lock_guard lock(mutex_);
  return remaining_;
}

std::uint64_t SimWorld::next_occurrence(std::uint64_t exposure_key) {
  std::lock_guard lock(mutex_);
  return occurrences_[exposure_key]++;
}

}  // namespace pinhole::sim
