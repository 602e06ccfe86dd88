#include "pinhole/acquisition/report/instrument_report.hpp"

namespace pinhole::acquisition {

namespace {

nlohmann::json identity_json(const std::string& driver, const std::string& name,
                             const drivers::DeviceIdentity& id) {
  return {{"driver", driver},           {"name", name},        {"vendor", id.vendor},
          {"model", id.model},          {"serial", id.serial}, {"firmware", id.firmware},
          {"connection", id.connection}};
}

}  // namespace

nlohmann::json devices_json(const Instrument& instrument) {
  nlohmann::json devices = nlohmann::json::object();
  if (const auto& s = instrument.stage)
    devices["stage"] = identity_json(s->driver(), s->name(), s->identity());
  if (const auto& d = instrument.detector) {
    auto& detector = devices["detector"] = identity_json(d->driver(), d->name(), d->identity());
    const drivers::DetectorCounters counters = d->counters();
    detector["frames"] = counters.frames;
    detector["stream"] = counters.stream;
  }
  if (const auto& l = instrument.light_path) {
    devices["light_path"] = identity_json(l->driver(), l->name(), l->identity());
  }
  // Not a device that identifies itself: what the hardware profile says of
  // the lens, as the stack's OME Instrument records it.
  if (const auto& o = instrument.objective) {
    devices["objective"] = {
        {"manufacturer", o->manufacturer},   {"model", o->model}, {"serial", o->serial},
        {"magnification", o->magnification}, {"na", o->na},       {"immersion", o->immersion},
        {"correction", o->correction}};
  }
  return devices;
}

std::vector<drivers::GroundTruth> image_truth(const Instrument& instrument,
                                              std::optional<double> at_s) {
  if (!instrument.context) return {};
  if (at_s) return instrument.context->knowledge().ground_truth_at(*at_s);
  return instrument.context->knowledge().ground_truth();
}

}  // namespace pinhole::acquisition
