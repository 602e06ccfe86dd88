#pragma once
// Photobleaching normalisation of one channel of a multi-pass stack, from the
// data alone.
//
// Model: every frame a channel takes bleaches its dye by the same fraction
// (the same power, dwell and field at every plane), so the plane a channel
// took as its f-th frame (f = 0, 1, ... in acquisition order) reads
//   x = b + exp(-rate * f) * s
// with b the dark level (background_level(), which does not bleach) and s the
// unbleached signal. A dual-pass scan interleaves two passes, so every plane of
// the last pass lies between two planes taken a whole pass earlier: their
// ratio is what fixes the rate. Over the bright voxels (all three planes at
// least a quarter of the stack's robust maximum above b) the sum of each such
// plane is compared with the mean of its neighbours', and so is the sum of
// each first-pass plane between two later ones. Both ratios also hold the
// specimen's own curvature along z, alike; the bleaching pulls them apart.
// The rate is the one for which the rescaled ratios agree (bisection). The same rate
// then rescales the whole channel, within each pass as well as between them,
// to its first frame:
//   y = b + (x - b) * exp(rate * f),  rounded, clamped to [0, max_value].
// One pass alone holds no such pairs: its bleaching cannot be told from the
// specimen's own variation along z, and the estimate is refused.

#include <cstdint>
#include <vector>

#include "pinhole/processing/channel_stack.hpp"

namespace pinhole::processing {

struct BleachEstimate {
  double rate_per_frame = 0.0;  // the model's rate (> 0: the signal fades)
  double background = 0.0;      // b
  int frames_per_pass = 0;      // frames between a plane and the next pass's plane beside it
  double pass_ratio =
      1.0;              // exp(-rate * frames_per_pass): a pass's brightness against the pass before
  int planes_used = 0;  // first- and last-pass planes with bright voxels
  std::uint64_t voxels_used = 0;
  // Spread (sd) of the per-plane ratios (plane / neighbours) after the
  // rescaling: how well one exponential describes the channel (0.01: the
  // planes agree to about 1 %).
  double plane_ratio_sd = 0.0;
};

// `acquisition_index[z]`: the channel's frame number of plane z; `pass[z]` its
// pass. std::invalid_argument when no plane lies between planes of another
// pass (a single pass), or there are no bright voxels there: the message says which.
BleachEstimate estimate_bleaching(const ChannelStack& stack,
                                  const std::vector<int>& acquisition_index,
                                  const std::vector<int>& pass);

// Rescales every plane to the channel's first frame (see the model above).
void normalise_bleaching(ChannelStack& stack, const std::vector<int>& acquisition_index,
                         const BleachEstimate& estimate);

}  // namespace pinhole::processing
