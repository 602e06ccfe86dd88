#pragma once

#include <cstddef>

namespace pinhole::processing {

// A non-owning view of one z-slice as it comes off the detector.
struct SliceView {
  int width = 0, height = 0;
  int bits = 8;                      // 8 or 16 (uint16 in native endianness)
  const void* data = nullptr;        // row-major
  std::size_t row_stride_bytes = 0;  // 0 = tightly packed
};

}  // namespace pinhole::processing
