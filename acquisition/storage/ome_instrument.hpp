#pragma once
// The OME Instrument of a stack, from what its planes' metadata say of the
// devices that made them (FrameMeta::detector, ::stage): the detector's
// identity as a Detector with each channel's gain and offset in its
// DetectorSettings, the stage's identity in a MapAnnotation of the Instrument
// (OME has no element for a focus drive), and the objective the hardware
// profile describes (FrameMeta::objective) as an Objective.

#include <optional>
#include <vector>

#include "ome_xml.hpp"
#include "stack_finalize.hpp"

namespace pinhole::acquisition::detail {

struct StackInstrument {
  OmeInstrument instrument;  // empty when no plane names a device
  // For each layout channel: its DetectorSettings (from its first plane), if any.
  std::vector<std::optional<OmeDetectorSettings>> channel_settings;
  // The objective the planes were imaged through (OmeImage::objective), if the profile named one.
  std::optional<int> objective;
};

StackInstrument instrument_of(const std::vector<PartialPlane>& planes, int size_c);

}  // namespace pinhole::acquisition::detail
