#pragma once

// The level of a channel whose objects clip (docs/measurement.md, "Clipped
// objects"): when more than half of the plateau sits at the top of the range
// and the blur is known, the contrast is read from the rim profiles below
// the clip (threshold/censored_step_fit.hpp) instead of the clipped
// interior, and the measurement is taken at the smoothed profile's steepest
// level with each surface element moved to where the true edge lies
// (clip_offset.hpp).

#include <array>
#include <optional>
#include <span>
#include <string>

#include "measure/clip_offset.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/slice.hpp"

namespace pinhole::processing::mc {

struct ClippedRims {
  std::optional<ClipOffset> offset;  // empty: the rims could not be read
  double contrast = 0;
  std::string note;  // what was done, or the estimate's own note and why not
};

// slices: the sample slices in z order at z_um (after the axial scale), on
// grid's pixels; psf_variance and prefilter_variance: um^2 per axis.
ClippedRims read_clipped_rims(const Grid& grid, std::span<const SliceView> slices,
                              std::span<const double> z_um, const IsoEstimate& estimate,
                              const std::array<double, 3>& psf_variance,
                              const std::array<double, 3>& prefilter_variance);

}  // namespace pinhole::processing::mc
