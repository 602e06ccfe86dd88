#pragma once
// The PSF estimated from a saved stack's own boundaries
// (processing/include/pinhole/processing/psf_estimate.hpp): for
// `pinhole measure --blur-sigma-um estimate` and `pinhole psf STACK`.

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "bad_input.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/psf_estimate.hpp"

namespace pinhole::cli {

// The estimate from channel c of the stack (all its planes held for the
// estimate, then let go); estimable is false when the stack's boundaries do
// not tell the blur.
processing::PsfEstimate read_stack_psf(acquisition::StackReader& reader, int channel,
                                       const std::array<double, 3>& voxel_um);
// The same, throwing BadInput, naming the stack, when it is not estimable
// (the reason, and what to pass instead).
processing::PsfEstimate estimate_stack_psf(acquisition::StackReader& reader, int channel,
                                           const std::array<double, 3>& voxel_um);

// "sigma_xy 0.106 +- 0.003 um, sigma_z 0.30 +- 0.01 um": uncertainties to
// their first significant digits, the values to the same place.
std::string describe_psf(const processing::PsfEstimate& estimate);

// The estimate as JSON (a measurement report's settings.psf, `pinhole psf --json`).
nlohmann::json psf_json(const processing::PsfEstimate& estimate);

}  // namespace pinhole::cli
