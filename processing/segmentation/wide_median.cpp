#include "segmentation/wide_median.hpp"

#include <algorithm>
#include <vector>

namespace pinhole::processing::segmentation {

void wide_median_16bit(const std::uint16_t* src, std::size_t src_stride_bytes, std::uint16_t* dst,
                       int width, int height, int size) {
  const int r = size / 2;
  auto row = [&](int y) {
    return reinterpret_cast<const std::uint16_t*>(reinterpret_cast<const unsigned char*>(src) +
                                                  std::size_t(std::clamp(y, 0, height - 1)) *
                                                      src_stride_bytes);
  };
  // Each output row reads its size rows once into a padded copy, so the
  // window's columns need no clamping.
  std::vector<std::uint16_t> band(std::size_t(size) * (width + 2 * r));
  std::vector<std::uint16_t> window(std::size_t(size) * size);
  const std::size_t band_width = std::size_t(width) + 2 * r;
  for (int y = 0; y < height; ++y) {
    for (int dy = -r; dy <= r; ++dy) {
      const std::uint16_t* in = row(y + dy);
      std::uint16_t* out = band.data() + std::size_t(dy + r) * band_width;
      std::fill(out, out + r, in[0]);
      std::copy(in, in + width, out + r);
      std::fill(out + r + width, out + band_width, in[width - 1]);
    }
    for (int x = 0; x < width; ++x) {
      std::size_t n = 0;
      for (int dy = 0; dy < size; ++dy) {
        const std::uint16_t* in = band.data() + std::size_t(dy) * band_width + x;
        for (int dx = 0; dx < size; ++dx) window[n++] = in[dx];
      }
      std::nth_element(window.begin(), window.begin() + n / 2, window.end());
      dst[std::size_t(y) * width + x] = window[n / 2];
    }
  }
}

}  // namespace pinhole::processing::segmentation
