#pragma once
// Which value each measurement setting of `pinhole measure` takes: the one
// given on the command line, else the one the stack recorded for the channel
// (the scan's own, recorded_settings.hpp), else the library default. The
// blur of the data (blur_sigma_um, the PSF) has one more source between the
// last two: the stack's optics metadata (channel_psf.hpp).

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "pinhole/processing/psf_estimate.hpp"

namespace pinhole::cli {

// What the command line gave; empty = not given.
struct MeasureOptions {
  std::optional<std::string> iso;  // "auto", a level, or "L1,L2,..." (a threshold series)
  std::optional<std::string> vertices;
  std::optional<std::string> ambiguity;
  std::optional<std::string> prefilter;
  std::optional<std::string> gaussian_sigma_um;  // "X,Y,Z"
  std::optional<std::string> blur_sigma_um;      // "X,Y,Z", "none" or "estimate"
  std::optional<double> min_object_um3;
  std::optional<double> axial_scale;
  std::optional<int> auto_iso_stride;
  std::optional<int> threads;
  std::optional<std::string> unmix;     // --unmix FILE
  std::optional<int> bleach_passes;     // --bleach-passes N
  bool ignore_stack_settings = false;  // --no-stack-settings
};

struct ChosenSettings {
  processing::MeasureSettings settings;
  std::vector<double> iso_levels;  // every --iso level (the first is settings.iso); empty = auto
  // Per reported setting: "command-line", "stack", "default", and for
  // blur_sigma_um also "ome-optics".
  nlohmann::json source = nlohmann::json::object();
  // Where blur_sigma_um comes from and what it was made of: {"source", ...}.
  nlohmann::json psf = nlohmann::json::object();
  std::vector<std::string> from_stack;  // the settings taken from the stack, in report order
  std::vector<std::string> from_stack_not_default;  // those of them the default would not give
  std::vector<std::string> warnings;    // recorded keys this version does not know
  // The blur is to be read from the planes (--blur-sigma-um estimate, or
  // neither given nor in the file): the caller estimates it and passes it to
  // use_psf_estimate(). Required: given on the command line, so refused when
  // the data cannot tell it.
  bool estimate_psf = false;
  bool estimate_required = false;
  // The chondron corrections (corrected_planes.hpp): the command line's, else
  // the stack's record; empty / 0: none.
  std::string unmix;
  int bleach_passes = 0;
};

// BadInput for an option that cannot be read, or a recorded setting that
// cannot (naming the stack, the channel, the key and the value).
ChosenSettings choose_measure_settings(const MeasureOptions& options,
                                       const acquisition::StackInfo& info, int channel);

// The blur read from the planes as the chosen one; one that is not estimable
// leaves no blur correction, with the reason in psf.
void use_psf_estimate(ChosenSettings& chosen, const processing::PsfEstimate& estimate);

// The psf object as one line of text ("blur correction: sigma 0.087, 0.087, 0.247 um ...").
std::string describe_psf(const ChosenSettings& chosen);

}  // namespace pinhole::cli
