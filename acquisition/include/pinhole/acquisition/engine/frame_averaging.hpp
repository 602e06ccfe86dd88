#pragma once

// Frame averaging (a channel's `averaging: {frames, mode}`): the frames
// grabbed at one z combined into the one plane the stack stores.

#include <vector>

#include "pinhole/drivers/frame.hpp"

namespace pinhole::acquisition {

// Combines `first` and `rest` (same size and format) into `first`, pixel by
// pixel: their mean rounded to the nearest grey level, or (sum) their sum
// clipped at the format's maximum. Throws std::invalid_argument when a frame
// of `rest` differs in size or format.
void combine_frames(drivers::Frame& first, const std::vector<drivers::Frame>& rest, bool sum);

}  // namespace pinhole::acquisition
