#pragma once
// How much of a dye shows in another channel, measured on a stack that holds
// only that dye, imaged in both channels (a single-stain control).
//
// Both channels lose their dark level (background_level()). The voxels used
// are the dye's bright ones: at least half of the robust maximum (the 99.9th
// percentile) of the dye's own channel above its dark level, and below the
// ADC's maximum in both channels. Over them the other channel is regressed on
// the own channel through the origin (bleed-through is proportional to the
// dye's signal), then the voxels whose residual is beyond 4 robust standard
// deviations are dropped and the fit repeated. The regression uses every
// bright voxel, not one ratio of means: it weights the voxels by their signal
// and gives the slope's standard error from the scatter about the line.

#include <cstdint>

#include "pinhole/processing/channel_stack.hpp"

namespace pinhole::processing {

struct BleedThroughFit {
  double slope = 0.0;           // other-channel signal per unit of own-channel signal
  double standard_error = 0.0;  // of the slope, from the residuals
  std::uint64_t voxels = 0;     // voxels in the final fit
  double own_background = 0.0;  // dark levels the fit took off
  double other_background = 0.0;
  double own_level = 0.0;  // the dye's robust maximum above the dark level, own channel
};

// std::invalid_argument when the stacks differ in shape or hold too few bright
// voxels (fewer than 100) to fit: the message says which.
BleedThroughFit fit_bleed_through(const ChannelStack& own, const ChannelStack& other);

}  // namespace pinhole::processing
