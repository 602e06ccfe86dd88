#pragma once
// An 8-bit grey PNG view of a frame for the live preview: Mono8 as it is,
// Mono16 stretched linearly from its darkest to its brightest pixel.

#include <cstdint>
#include <string>

#include "pinhole/drivers/frame.hpp"

namespace pinhole::acquisition::daemon {

// The PNG file's bytes. Throws std::runtime_error if libpng refuses the frame.
std::string encode_frame_png(const drivers::Frame& frame);

}  // namespace pinhole::acquisition::daemon
