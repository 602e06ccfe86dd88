#include "pinhole/acquisition/config_kind.hpp"

#include <map>
#include <set>

#include <fmt/format.h>

#include "pinhole/acquisition/engine/instrument.hpp"
#include "pinhole/acquisition/engine/instrument_check.hpp"
#include "pinhole/acquisition/plan/plan_series.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/drivers/dye.hpp"

namespace pinhole::acquisition {

std::string_view to_string(ConfigKind kind) {
  switch (kind) {
    case ConfigKind::ScanPlan: return "scan plan";
    case ConfigKind::ScanPlanList: return "list of scan plans";
    case ConfigKind::HardwareProfile: return "hardware profile";
    case ConfigKind::DyeLibrary: return "dye library";
    case ConfigKind::Specimen: return "specimen";
  }
  return "config";
}

namespace {
// Drivers that open nothing real, so validation may build the whole instrument.
bool is_simulated(const drivers::ConfigNode& section) {
  return section.has("driver") && section.string("driver") == "sim";
}
}  // namespace

void validate_hardware_profile(const std::filesystem::path& path) {
  const drivers::ConfigNode root = drivers::ConfigNode::load_file(path);
  const drivers::Registry registry = default_registry();
  bool all_simulated = true;
  for (const char* section : {"stage", "detector", "light_path"}) {
    const drivers::ConfigNode s = root.child(section);
    const std::string driver = s.child("driver").as_string();
    const auto known = std::string(section) == "stage"      ? registry.stage_drivers()
                       : std::string(section) == "detector" ? registry.detector_drivers()
                                                            : registry.light_path_drivers();
    if (std::find(known.begin(), known.end(), driver) == known.end()) {
      s.child("driver").fail(fmt::format("names an unknown driver '{}' (known: {})", driver,
                                         fmt::join(known, ", ")));
    }
    all_simulated &= is_simulated(s);
  }
  if (all_simulated) {
    open_instrument(path, registry);  // checks every parameter; nothing real is opened
  } else {
    root.allow_only(
        {"name", "description", "pixel_um", "objective", "simulation", "stage", "detector", "light_path"});
    calibrated_pixel_um(root);
    objective_of(root);
    // Real devices stay closed: their sections are read as their drivers read
    // them; the simulated ones are built as above.
    drivers::DeviceContext context(root);
    registry.check_stage(root.child("stage"), context);
    registry.check_detector(root.child("detector"), context);
    registry.check_light_path(root.child("light_path"), context);
  }
}

ConfigKind validate_config_file(const std::filesystem::path& path, std::vector<std::string>* warnings) {
  const drivers::ConfigNode root = drivers::ConfigNode::load_file(path);
  if (root.has("channels") || root.has("stack") || is_plan_list(root)) {
    const PlanSeries series = parse_plan_series(root);
    std::map<std::filesystem::path, InstrumentTraits> instruments;
    std::set<std::string> said;  // an entry that inherits a weak channel warns once, at the shared key
    for (std::size_t i = 0; i < series.scans.size(); ++i) {
      const ScanPlan& plan = series.scans[i];
      auto it = instruments.find(plan.hardware_profile);
      if (it == instruments.end()) {
        try {
          validate_hardware_profile(plan.hardware_profile);
          it = instruments.emplace(plan.hardware_profile, traits_of_profile(plan.hardware_profile)).first;
        } catch (const drivers::ConfigError& e) {
          if (e.line() != 0) throw;  // the profile's own error, with its own position
          // An entry's `hardware` is its own or the shared one, each at the place it was written.
          const drivers::ConfigNode where =
              series.is_list ? root.child("scans").elements()[i].child("hardware") : root.child("hardware");
          where.fail(fmt::format("cannot read hardware profile {}", plan.hardware_profile.string()));
        }
      }
      for (std::string& w : check_plan_on_instrument(plan, it->second)) {
        if (warnings && said.insert(w).second) warnings->push_back(std::move(w));
      }
    }
    return series.is_list ? ConfigKind::ScanPlanList : ConfigKind::ScanPlan;
  }
  if (root.has("stage") || root.has("detector") || root.has("light_path")) {
    validate_hardware_profile(path);
    return ConfigKind::HardwareProfile;
  }
  if (root.has("dyes")) {
    drivers::DyeLibrary::from_config(root);
    return ConfigKind::DyeLibrary;
  }
  if (root.has("objects")) {
    // Its dyes are checked against the library beside its folder
    // (config/specimens/ -> config/dyes.yaml), where the shipped profiles find both.
    const std::filesystem::path library = path.parent_path().parent_path() / "dyes.yaml";
    if (!std::filesystem::exists(library)) {
      root.child("objects").fail(fmt::format(
          "belongs to a specimen, whose dyes are checked against {}, which does not exist", library.string()));
    }
    check_specimen(root, library);
    return ConfigKind::Specimen;
  }
  root.fail("is not a scan plan (channels, stack), hardware profile (stage, detector, light_path), "
            "dye library (dyes) or specimen (objects)");
}

}  // namespace pinhole::acquisition
