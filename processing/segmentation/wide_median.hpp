#pragma once

// The median of a size x size window over a 16-bit slice for the sizes
// OpenCV's medianBlur takes only in 8 bits (from 7 up), with the edge pixels
// repeated outwards as medianBlur repeats them. A selection per pixel: about
// size^2 operations each, slower than OpenCV's histogram median of 8-bit
// slices, which is why only this case comes here.

#include <cstddef>
#include <cstdint>

namespace pinhole::processing::segmentation {

// src: rows of src_stride_bytes; dst: width x height, tightly packed.
void wide_median_16bit(const std::uint16_t* src, std::size_t src_stride_bytes, std::uint16_t* dst,
                       int width, int height, int size);

}  // namespace pinhole::processing::segmentation
