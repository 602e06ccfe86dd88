#pragma once
// What a stack says of each channel beyond its pixels: the settings pinhole
// measured it with, and the optics it was imaged through.

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pinhole::acquisition {

using KeyValues = std::vector<std::pair<std::string, std::string>>;

// The OME MapAnnotation namespace of a channel's measurement settings (key/value
// pairs, acquisition/report/recorded_settings.hpp), linked from its Channel.
inline constexpr std::string_view kMeasurementNamespace =
    "https://github.com/pinhole/ome/v1/measurement";

// The optics a channel was imaged with, as its OME metadata state them: the
// Image's Objective (through ObjectiveSettings, or the Instrument's only one)
// and the Channel's own attributes. Empty where the file says nothing; a value
// the file gives in a form that cannot be read is left empty too and named in
// `unreadable`, so a stack with odd optics still opens.
struct ChannelOptics {
  std::optional<double> lens_na;
  // Objective@CalibratedMagnification, else @NominalMagnification
  std::optional<double> magnification;
  std::string immersion;  // ObjectiveSettings@Medium, else Objective@Immersion
  // ObjectiveSettings@RefractiveIndex: of the immersion medium
  std::optional<double> refractive_index;
  std::optional<double> excitation_nm;
  std::optional<double> emission_nm;
  // Channel@PinholeSize: the pinhole itself, not back-projected into the sample
  std::optional<double> pinhole_diameter_um;
  std::string acquisition_mode;  // Channel@AcquisitionMode, e.g. LaserScanningConfocalMicroscopy
  std::vector<std::string> unreadable;  // e.g. Objective LensNA="1,4" is not a positive number
};

}  // namespace pinhole::acquisition
