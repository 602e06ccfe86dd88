#include <algorithm>
#include <array>

#include "pinhole/processing/prefilter.hpp"

namespace pinhole::processing {
namespace {

template <class T>
void median(const T* src, T* dst, int w, int h) {
  std::array<T, 9> window;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int n = 0;
      for (int yy = std::max(0, y - 1); yy <= std::min(h - 1, y + 1); ++yy) {
        for (int xx = std::max(0, x - 1); xx <= std::min(w - 1, x + 1); ++xx) {
          window[n++] = src[std::size_t(yy) * w + xx];
        }
      }
      std::nth_element(window.begin(), window.begin() + n / 2, window.begin() + n);
      dst[std::size_t(y) * w + x] = window[n / 2];
    }
  }
}

}  // namespace

void median_3x3(const std::uint8_t* src, std::uint8_t* dst, int w, int h) { median(src, dst, w, h); }
void median_3x3(const std::uint16_t* src, std::uint16_t* dst, int w, int h) { median(src, dst, w, h); }

}  // namespace pinhole::processing
