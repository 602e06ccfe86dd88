#pragma once
// Maps the `driver:` name of a hardware profile section to a factory.
//
// Layers register their drivers explicitly (sim::register_drivers, ...), so
// nothing depends on static-initialisation order or on the linker keeping
// otherwise unreferenced objects.

#include <any>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pinhole/drivers/clock.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/detector.hpp"
#include "pinhole/drivers/instrument_knowledge.hpp"
#include "pinhole/drivers/light_path.hpp"
#include "pinhole/drivers/stage.hpp"

namespace pinhole::drivers {

// State shared by the devices of one instrument while they are built: the whole
// profile (for sections several drivers read, like `simulation`), the clock, and
// objects drivers of one family share (the simulator's specimen and world).
class DeviceContext {
 public:
  explicit DeviceContext(ConfigNode profile);

  const ConfigNode& profile() const { return profile_; }
  std::shared_ptr<Clock> clock() const { return clock_; }
  void set_clock(std::shared_ptr<Clock> clock) { clock_ = std::move(clock); }

  // What the instrument knows beyond its frames (instrument_knowledge.hpp):
  // what a driver declared, else the knowledge of a rig that knows nothing.
  const InstrumentKnowledge& knowledge() const;
  void declare_knowledge(std::shared_ptr<const InstrumentKnowledge> knowledge) {
    knowledge_ = std::move(knowledge);
  }

  // Returns the object stored under `key`, creating it with `make` the first time.
  template <class T>
  std::shared_ptr<T> shared(const std::string& key, const std::function<std::shared_ptr<T>()>& make) {
    auto it = shared_.find(key);
    if (it == shared_.end()) it = shared_.emplace(key, std::any(make())).first;
    return std::any_cast<std::shared_ptr<T>>(it->second);
  }

 private:
  ConfigNode profile_;
  std::shared_ptr<Clock> clock_;
  std::shared_ptr<const InstrumentKnowledge> knowledge_;
  std::map<std::string, std::any> shared_;
};

using StageFactory = std::function<std::unique_ptr<Stage>(const ConfigNode&, DeviceContext&)>;
using DetectorFactory = std::function<std::unique_ptr<Detector>(const ConfigNode&, DeviceContext&)>;
using LightPathFactory =
    std::function<std::unique_ptr<LightPath>(const ConfigNode&, DeviceContext&)>;
// Reads a section as its driver does (keys, types, ranges) without opening a
// device; real drivers register one so `pinhole validate` never touches hardware.
using SectionCheck = std::function<void(const ConfigNode&)>;

class Registry {
 public:
  void add_stage(const std::string& driver, StageFactory factory, SectionCheck check = {});
  void add_detector(const std::string& driver, DetectorFactory factory, SectionCheck check = {});
  void add_light_path(const std::string& driver, LightPathFactory factory, SectionCheck check = {});

  // `section` holds `driver: NAME` plus that driver's parameters; an unknown
  // driver is a ConfigError at the `driver` key listing the known ones.
  std::unique_ptr<Stage> make_stage(const ConfigNode& section, DeviceContext& context) const;
  std::unique_ptr<Detector> make_detector(const ConfigNode& section, DeviceContext& context) const;
  std::unique_ptr<LightPath> make_light_path(const ConfigNode& section,
                                             DeviceContext& context) const;

  // Validates a section without opening real hardware: the driver's check when
  // it registered one; otherwise (simulated devices, which touch nothing) the
  // device is built in `context` and dropped. ConfigError on the first problem.
  void check_stage(const ConfigNode& section, DeviceContext& context) const;
  void check_detector(const ConfigNode& section, DeviceContext& context) const;
  void check_light_path(const ConfigNode& section, DeviceContext& context) const;

  std::vector<std::string> stage_drivers() const;
  std::vector<std::string> detector_drivers() const;
  std::vector<std::string> light_path_drivers() const;

 private:
  std::map<std::string, StageFactory> stages_;
  std::map<std::string, DetectorFactory> detectors_;
  std::map<std::string, LightPathFactory> light_paths_;
  std::map<std::string, SectionCheck> checks_;  // by "stage:NAME", "detector:NAME", "light_path:NAME"
};

}  // namespace pinhole::drivers
