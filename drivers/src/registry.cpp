#include "pinhole/drivers/registry.hpp"

#include <fmt/format.h>

namespace pinhole::drivers {

DeviceContext::DeviceContext(ConfigNode profile)
    : profile_(std::move(profile)), clock_(std::make_shared<SteadyClock>()) {}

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

void Registry::add_stage(const std::string& driver, StageFactory factory) {
  stages_[driver] = std::move(factory);
}
void Registry::add_detector(const std::string& driver, DetectorFactory factory) {
  detectors_[driver] = std::move(factory);
}
void Registry::add_light_path(const std::string& driver, LightPathFactory factory) {
  light_paths_[driver] = std::move(factory);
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

std::vector<std::string> Registry::stage_drivers() const { return names_of(stages_); }
std::vector<std::string> Registry::detector_drivers() const { return names_of(detectors_); }
std::vector<std::string> Registry::light_path_drivers() const { return names_of(light_paths_); }

}  // namespace pinhole::drivers
