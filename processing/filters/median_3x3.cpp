#include <algorithm>
#include <array>
#include <vector>

#include "pinhole/processing/prefilter.hpp"

namespace pinhole::processing {
namespace {

// The median of the part of the 3x3 window inside the image (the upper
// middle of an even count): the border pixels.
template <class T>
T clipped_window_median(const T* src, int w, int h, int x, int y) {
  std::array<T, 9> window{};  // (zeroed only to quiet a false maybe-uninitialized once inlined)
  int n = 0;
  for (int yy = std::max(0, y - 1); yy <= std::min(h - 1, y + 1); ++yy) {
    for (int xx = std::max(0, x - 1); xx <= std::min(w - 1, x + 1); ++xx) {
      window[n++] = src[std::size_t(yy) * w + xx];
    }
  }
  std::nth_element(window.begin(), window.begin() + n / 2, window.begin() + n);
  return window[n / 2];
}

template <class T>
T median_of_3(T a, T b, T c) {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

// Inside the border: with each column of three sorted (lo <= mid <= hi), the
// median of the nine is the median of (the largest lo, the median mid, the
// smallest hi) - the same value nth_element picks, in min/max only, so the
// compiler vectorises the row. A column's sort serves the three pixels that
// share it.
template <class T>
void median(const T* src, T* dst, int w, int h) {
  auto border = [&](int x, int y) { dst[std::size_t(y) * w + x] = clipped_window_median(src, w, h, x, y); };
  for (int x = 0; x < w; ++x) {
    border(x, 0);
    if (h > 1) border(x, h - 1);
  }
  for (int y = 1; y + 1 < h; ++y) {
    border(0, y);
    if (w > 1) border(w - 1, y);
  }
  if (w < 3 || h < 3) return;
  std::vector<T> lo(static_cast<std::size_t>(w)), mid(lo), hi(lo);
  for (int y = 1; y + 1 < h; ++y) {
    const T* up = src + std::size_t(y - 1) * w;
    const T* row = src + std::size_t(y) * w;
    const T* down = src + std::size_t(y + 1) * w;
    for (int x = 0; x < w; ++x) {
      const T a = std::min(up[x], row[x]), b = std::max(up[x], row[x]);
      const T c = std::min(b, down[x]);
      lo[x] = std::min(a, c);
      mid[x] = std::max(a, c);
      hi[x] = std::max(b, down[x]);
    }
    T* out = dst + std::size_t(y) * w;
    for (int x = 1; x + 1 < w; ++x) {
      const T most_lo = std::max(std::max(lo[x - 1], lo[x]), lo[x + 1]);
      const T least_hi = std::min(std::min(hi[x - 1], hi[x]), hi[x + 1]);
      out[x] = median_of_3(most_lo, median_of_3(mid[x - 1], mid[x], mid[x + 1]), least_hi);
    }
  }
}

}  // namespace

void median_3x3(const std::uint8_t* src, std::uint8_t* dst, int w, int h) { median(src, dst, w, h); }
void median_3x3(const std::uint16_t* src, std::uint16_t* dst, int w, int h) { median(src, dst, w, h); }

}  // namespace pinhole::processing
