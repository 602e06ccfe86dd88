#pragma once
// The PSF estimated from a saved stack's own boundaries
// (processing/include/pinhole/processing/psf_estimate.hpp): for
// `pinhole measure --blur-sigma-um estimate` and `pinhole psf STACK`.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "measure_args.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "pinhole/processing/psf_estimate.hpp"

namespace pinhole::cli {

// --blur-sigma-um estimate
bool wants_psf_estimate(const MeasureArgs& args);

// The estimate from channel c of the stack (all its planes held for the
// estimate, then let go). Throws BadInput, naming the stack, when the stack's
// boundaries do not tell the blur (the reason, and what to pass instead).
processing::PsfEstimate estimate_stack_psf(acquisition::StackReader& reader, int channel,
                                           const std::array<double, 3>& voxel_um);

// With --blur-sigma-um estimate: the estimate, set as the settings' blur;
// otherwise nothing.
std::optional<processing::PsfEstimate> apply_psf_estimate(const MeasureArgs& args,
                                                          acquisition::StackReader& reader,
                                                          int channel,
                                                          const std::array<double, 3>& voxel_um,
                                                          processing::MeasureSettings& settings);

// "sigma_xy 0.106 +- 0.003 um, sigma_z 0.30 +- 0.01 um": uncertainties to
// their first significant digits, the values to the same place.
std::string describe_psf(const processing::PsfEstimate& estimate);

// The estimate as JSON, and recorded in a measurement report's settings
// (blur_sigma_source: "estimated", psf_estimate: the estimate).
nlohmann::json psf_json(const processing::PsfEstimate& estimate);
void record_psf_estimate(nlohmann::json& report, const processing::PsfEstimate& estimate);

}  // namespace pinhole::cli
