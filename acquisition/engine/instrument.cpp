#include "pinhole/acquisition/engine/instrument.hpp"

#include <fmt/format.h>

#include "pinhole/drivers/aravis/aravis.hpp"
#include "pinhole/drivers/usb/usb.hpp"
#include "pinhole/drivers/v4l2/v4l2.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/sim/sim.hpp"

namespace pinhole::acquisition {

void check_specimen(const drivers::ConfigNode& root, const std::filesystem::path& dye_library) {
  sim::load_specimen(root, drivers::DyeLibrary::load(dye_library), 1);
}

drivers::Registry default_registry() {
  drivers::Registry registry;
  sim::register_drivers(registry);
  drivers::aravis::register_drivers(registry);
  drivers::usb::register_drivers(registry);
  drivers::v4l2::register_drivers(registry);
  return registry;
}

Instrument::~Instrument() {
  // Devices first: they may still talk to shared state in the context.
  light_path.reset();
  detector.reset();
  stage.reset();
}

double calibrated_pixel_um(const drivers::ConfigNode& root) {
  // A real rig states its calibration at the top; a simulated one may leave it
  // to `simulation.pixel_um`, which is what it renders with.
  std::optional<double> simulated;
  if (auto sim = root.optional_child("simulation"); sim && sim->has("pixel_um")) {
    simulated = sim->positive("pixel_um");
  }
  if (!root.has("pixel_um")) {
    if (simulated) return *simulated;
    root.child("pixel_um");  // fails: "pixel_um is required"
  }
  const double pixel_um = root.number_in("pixel_um", 0.001, 1000.0);
  if (simulated && *simulated != pixel_um) {
    root.child("pixel_um").fail(fmt::format("must equal simulation.pixel_um ({}) on a simulated rig", *simulated));
  }
  return pixel_um;
}

std::optional<drivers::FrameObjective> objective_of(const drivers::ConfigNode& root) {
  const auto node = root.optional_child("objective");
  if (!node) return std::nullopt;
  node->allow_only({"manufacturer", "model", "serial", "magnification", "na", "immersion", "correction"});
  drivers::FrameObjective o;
  o.manufacturer = node->string_or("manufacturer", "");
  o.model = node->string_or("model", "");
  o.serial = node->string_or("serial", "");
  if (node->has("magnification")) o.magnification = node->number_in("magnification", 0.1, 1000.0);
  if (node->has("na")) o.na = node->number_in("na", 0.01, 1.7);
  // Written as in the OME model, or in lower case / with dashes (water-dipping).
  static const std::pair<const char*, const char*> immersions[] = {
      {"oil", "Oil"},     {"water", "Water"}, {"water-dipping", "WaterDipping"}, {"air", "Air"},
      {"multi", "Multi"}, {"glycerol", "Glycerol"}, {"other", "Other"}};
  if (node->has("immersion")) {
    const std::string written = node->choice(
        "immersion", {"oil", "water", "water-dipping", "air", "multi", "glycerol", "other", "Oil", "Water",
                      "WaterDipping", "Air", "Multi", "Glycerol", "Other"});
    for (const auto& [key, ome] : immersions)
      if (written == key || written == ome) o.immersion = ome;
  }
  if (node->has("correction")) {
    o.correction = node->choice("correction", {"UV", "PlanApo", "PlanFluor", "SuperFluor", "VioletCorrected", "Achro",
                                               "Achromat", "Fluor", "Fl", "Fluar", "Neofluar", "Fluotar", "Apo",
                                               "PlanNeofluar", "Other"});
  }
  if (auto sim = root.optional_child("simulation"); sim && o.na > 0.0) {
    if (auto so = sim->optional_child("objective"); so && so->has("na") && so->number("na") != o.na) {
      node->child("na").fail(fmt::format("must equal simulation.objective.na ({}) on a simulated rig", so->number("na")));
    }
  }
  return o;
}

Instrument open_instrument(const std::filesystem::path& profile,
                           const drivers::Registry& registry) {
  return open_instrument(drivers::ConfigNode::load_file(profile), profile, registry);
}

Instrument open_instrument_for(const ScanPlan& plan, const drivers::Registry& registry) {
  drivers::ConfigNode root = drivers::ConfigNode::load_file(plan.hardware_profile);
  if (plan.simulated_specimen) {
    if (!root.has("simulation")) {
      throw drivers::ConfigError(plan.source.string(), 0, 0, "simulation.specimen",
                                 fmt::format("needs a simulated instrument, and {} has no simulation section",
                                             plan.hardware_profile.string()));
    }
    if (!std::filesystem::exists(*plan.simulated_specimen)) {
      throw drivers::ConfigError(plan.source.string(), 0, 0, "simulation.specimen",
                                 fmt::format("names {}, which does not exist", plan.simulated_specimen->string()));
    }
    root = root.with_value("simulation.specimen", std::filesystem::absolute(*plan.simulated_specimen).string());
  }
  return open_instrument(root, plan.hardware_profile, registry);
}

Instrument open_instrument(const drivers::ConfigNode& root, const std::filesystem::path& profile,
                           const drivers::Registry& registry) {
  root.allow_only(
      {"name", "description", "pixel_um", "objective", "simulation", "stage", "detector", "light_path"});
  Instrument instrument;
  instrument.name = root.string("name");
  instrument.description = root.string_or("description", "");
  instrument.profile = profile;
  instrument.pixel_um = calibrated_pixel_um(root);
  instrument.objective = objective_of(root);
  instrument.context = std::make_unique<drivers::DeviceContext>(root);
  instrument.stage = registry.make_stage(root.child("stage"), *instrument.context);
  instrument.detector = registry.make_detector(root.child("detector"), *instrument.context);
  instrument.light_path = registry.make_light_path(root.child("light_path"), *instrument.context);
  instrument.clock = instrument.context->clock();
  return instrument;
}

}  // namespace pinhole::acquisition
