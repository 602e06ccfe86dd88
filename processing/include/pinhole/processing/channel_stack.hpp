#pragma once
// One channel of a z-stack held whole, for the corrections that need every
// plane of a channel at once (spectral unmixing, bleach normalisation): the
// planes in grid (z) order, each width x height values of 0..max_value.

#include <cstdint>
#include <vector>

namespace pinhole::processing {

struct ChannelStack {
  int width = 0;
  int height = 0;
  int max_value = 255;  // 255 for 8-bit data, 65535 for 16-bit
  std::vector<std::vector<std::uint16_t>> planes;

  std::size_t plane_pixels() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
};

// The dark level of a stack that is mostly background (offset, dark counts,
// stray light): the mean of the values within 3 robust standard deviations
// (1.4826 MAD, at least 1 grey value) of the median. The mean, not the median,
// because integer data whose noise is below a grey value have a median that
// misses the mean by up to half a grey value, which is a large share of a
// faint bleed-through signal.
double background_level(const ChannelStack& stack);

// The value below which `fraction` of the stack's values lie (0.999: a robust maximum).
double stack_percentile(const ChannelStack& stack, double fraction);

}  // namespace pinhole::processing
