#include "pinhole/acquisition/engine/instrument_traits.hpp"

#include "pinhole/sim/sim.hpp"
#include "pinhole/sim/sim_devices.hpp"

namespace pinhole::acquisition {

namespace {

// What the simulator's light path accepts as an emission band.
constexpr std::array<double, 2> kSimEmissionRangeNm{300.0, 1200.0};

bool is_sim(const drivers::ConfigNode& section) {
  return section.has("driver") && section.child("driver").as_string() == "sim";
}

std::string profile_specimen(const drivers::ConfigNode& root) {
  const auto sim = root.optional_child("simulation");
  if (!sim || !sim->has("specimen")) return "";
  return sim->resolve_path(sim->string("specimen")).lexically_normal().string();
}

void add_detector_traits(const drivers::Detector& detector, drivers::DeviceContext& context,
                         InstrumentTraits& traits) {
  const auto* pmt = dynamic_cast<const sim::SimDetector*>(&detector);
  if (!pmt) return;
  const auto& p = pmt->model().params();
  traits.gain_range = std::array<double, 2>{p.min_voltage, p.max_voltage};
  traits.point_scanner_default_dwell_us = p.default_pixel_dwell_us;
  if (const auto world = sim::find_world(context)) {
    traits.field_px = std::array<std::uint32_t, 2>{world->params().field_width_px,
                                                   world->params().field_height_px};
  }
  traits.images_simulated_specimen = true;
  traits.profile_specimen = profile_specimen(context.profile());
}

}  // namespace

InstrumentTraits traits_of(const Instrument& instrument) {
  InstrumentTraits traits;
  traits.profile = instrument.profile.string();
  traits.name = instrument.name;
  if (instrument.stage) traits.travel = instrument.stage->limits();
  if (instrument.light_path) {
    traits.laser_lines_nm = instrument.light_path->laser_lines_nm();
    if (instrument.light_path->driver() == "sim") traits.emission_range_nm = kSimEmissionRangeNm;
  }
  if (instrument.detector && instrument.context)
    add_detector_traits(*instrument.detector, *instrument.context, traits);
  return traits;
}

InstrumentTraits traits_of_profile(const std::filesystem::path& profile) {
  const drivers::ConfigNode root = drivers::ConfigNode::load_file(profile);
  const drivers::ConfigNode stage = root.child("stage"), detector = root.child("detector"),
                            light_path = root.child("light_path");
  if (is_sim(stage) && is_sim(detector) && is_sim(light_path)) {
    return traits_of(open_instrument(root, profile, default_registry()));
  }
  // A rig with real devices: the simulated ones are built, the real ones read
  // from the keys their drivers read (travel_um, laser_lines_nm).
  InstrumentTraits traits;
  traits.profile = profile.string();
  traits.name = root.string_or("name", "");
  drivers::DeviceContext context(root);
  const drivers::Registry registry = default_registry();
  if (is_sim(stage)) {
    traits.travel = registry.make_stage(stage, context)->limits();
  } else if (stage.has("travel_um")) {
    const auto travel = stage.child("travel_um").as_numbers();
    if (travel.size() == 2) traits.travel = drivers::TravelLimits{travel[0], travel[1]};
  }
  if (is_sim(light_path)) {
    traits.laser_lines_nm = registry.make_light_path(light_path, context)->laser_lines_nm();
    traits.emission_range_nm = kSimEmissionRangeNm;
  } else if (light_path.has("laser_lines_nm")) {
    traits.laser_lines_nm = light_path.child("laser_lines_nm").as_numbers();
  }
  if (is_sim(detector))
    add_detector_traits(*registry.make_detector(detector, context), context, traits);
  return traits;
}

}  // namespace pinhole::acquisition
