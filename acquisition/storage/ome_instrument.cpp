#include "ome_instrument.hpp"

#include <algorithm>

namespace pinhole::acquisition::detail {
namespace {

OmeKeyValues device_pairs(const drivers::FrameDevice& d, const std::string& prefix) {
  OmeKeyValues out = {{prefix + "driver", d.driver}, {prefix + "name", d.name}};
  const std::pair<const char*, const std::string*> fields[] = {{"vendor", &d.identity.vendor},
                                                               {"model", &d.identity.model},
                                                               {"serial", &d.identity.serial},
                                                               {"firmware", &d.identity.firmware},
                                                               {"connection", &d.identity.connection}};
  for (const auto& [key, value] : fields) {
    if (!value->empty()) out.emplace_back(prefix + key, *value);
  }
  return out;
}

}  // namespace

StackInstrument instrument_of(const std::vector<PartialPlane>& planes, int size_c) {
  StackInstrument out;
  out.channel_settings.resize(static_cast<std::size_t>(std::max(size_c, 0)));
  std::vector<drivers::FrameDevice> detectors;
  std::vector<bool> seen(out.channel_settings.size(), false);
  // Planes recovered from a partial file name the devices in the first entry
  // only (partial_journal.hpp); the others were taken with the same ones.
  const drivers::FrameDevice* stage = nullptr;
  const drivers::FrameDevice* scan_detector = nullptr;
  for (const PartialPlane& p : planes) {
    if (!stage && !p.meta.stage.empty()) stage = &p.meta.stage;
    if (!scan_detector && !p.meta.detector.empty()) scan_detector = &p.meta.detector;
  }
  for (const PartialPlane& p : planes) {
    const auto c = static_cast<std::size_t>(p.index.c);
    if (!scan_detector || c >= seen.size() || seen[c]) continue;
    seen[c] = true;
    const drivers::FrameDevice& d = p.meta.detector.empty() ? *scan_detector : p.meta.detector;
    auto it = std::find(detectors.begin(), detectors.end(), d);
    if (it == detectors.end()) it = detectors.insert(detectors.end(), d);
    out.channel_settings[c] = OmeDetectorSettings{static_cast<int>(it - detectors.begin()), p.meta.gain, p.meta.offset};
  }
  for (const drivers::FrameDevice& d : detectors) {
    OmeDetector detector;
    detector.spec = {d.identity.vendor, d.identity.model, d.identity.serial};
    detector.type = d.type;
    detector.annotation = device_pairs(d, "");
    out.instrument.detectors.push_back(std::move(detector));
  }
  if (stage) out.instrument.annotation = device_pairs(*stage, "stage.");
  for (const PartialPlane& p : planes) {
    if (!p.meta.objective) continue;
    const drivers::FrameObjective& o = *p.meta.objective;
    OmeObjective objective;
    objective.spec = {o.manufacturer, o.model, o.serial};
    if (o.magnification > 0.0) objective.nominal_magnification = o.magnification;
    if (o.na > 0.0) objective.lens_na = o.na;
    objective.immersion = o.immersion;
    objective.correction = o.correction;
    out.instrument.objectives.push_back(std::move(objective));
    out.objective = 0;
    break;
  }
  return out;
}

}  // namespace pinhole::acquisition::detail
