#include "pinhole/drivers/registry.hpp"

#include <fmt/format.h>

namespace pinhole::drivers {

DeviceContext::DeviceContext(ConfigNode profile)
    : profile_(std::move(profile)), clock_(std::make_shared<SteadyClock>()) {}

const InstrumentKnowledge& DeviceContext::knowledge() const {
  static const InstrumentKnowledge nothing;
  return knowledge_ ? *knowledge_ : nothing;
}

namespace {

template <class Map>
std::vector<std::string> names_of(const Map& map) {
  std::vector<std::string> names;
  for (const auto& [name, factory] : map) names.push_back(name);
  return names;
}

// Finds the factory for `section.driver`, or fails at that key listing what exists.
template <class Map>
const typename Map::mapped_type& factory_for(const Map& map, const ConfigNode& section,
                                             const char* kind) {
  const ConfigNode driver = section.child("driver");
  const std::string name = driver.as_string();
  auto it = map.find(name);
  if (it == map.end()) {
    const auto known = names_of(map);
    driver.fail(fmt::format("unknown {} driver '{}' (known: {})", kind, name,
                            known.empty() ? std::string("none") : fmt::format("{}", fmt::join(known, ", "))));
  }
  return it->second;
}

}  // namespace

void Registry::add_stage(const std::string& driver, StageFactory factory, SectionCheck check) {
  stages_[driver] = std::move(factory);
  if (check) checks_["stage:" + driver] = std::move(check);
}
void Registry::add_detector(const std::string& driver, DetectorFactory factory, SectionCheck check) {
  detectors_[driver] = std::move(factory);
  if (check) checks_["detector:" + driver] = std::move(check);
}
void Registry::add_light_path(const std::string& driver, LightPathFactory factory, SectionCheck check) {
  light_paths_[driver] = std::move(factory);
  if (check) checks_["light_path:" + driver] = std::move(check);
}

std::unique_ptr<Stage> Registry::make_stage(const ConfigNode& section,
                                            DeviceContext& context) const {
  return factory_for(stages_, section, "stage")(section, context);
}
std::unique_ptr<Detector> Registry::make_detector(const ConfigNode& section,
                                                  DeviceContext& context) const {
  return factory_for(detectors_, section, "detector")(section, context);
}
std::unique_ptr<LightPath> Registry::make_light_path(const ConfigNode& section,
                                                     DeviceContext& context) const {
  return factory_for(light_paths_, section, "light path")(section, context);
}

namespace {
// The registered check, or null: looked up after factory_for() has named an unknown driver.
const SectionCheck* check_for(const std::map<std::string, SectionCheck>& checks, const char* kind,
                              const ConfigNode& section) {
  const auto it = checks.find(std::string(kind) + ":" + section.child("driver").as_string());
  return it == checks.end() ? nullptr : &it->second;
}
}  // namespace

void Registry::check_stage(const ConfigNode& section, DeviceContext& context) const {
  const auto& factory = factory_for(stages_, section, "stage");
  if (const SectionCheck* check = check_for(checks_, "stage", section)) return (*check)(section);
  factory(section, context);
}
void Registry::check_detector(const ConfigNode& section, DeviceContext& context) const {
  const auto& factory = factory_for(detectors_, section, "detector");
  if (const SectionCheck* check = check_for(checks_, "detector", section)) return (*check)(section);
  factory(section, context);
}
void Registry::check_light_path(const ConfigNode& section, DeviceContext& context) const {
  const auto& factory = factory_for(light_paths_, section, "light path");
  if (const SectionCheck* check = check_for(checks_, "light_path", section)) return (*check)(section);
  factory(section, context);
}

std::vector<std::string> Registry::stage_drivers() const { return names_of(stages_); }
std::vector<std::string> Registry::detector_drivers() const { return names_of(detectors_); }
std::vector<std::string> Registry::light_path_drivers() const { return names_of(light_paths_); }

}  // namespace pinhole::drivers
