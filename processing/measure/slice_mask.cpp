#include "measure/slice_mask.hpp"

#include "measure/sample_range.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace pinhole::processing::mc {
namespace {

// Sets the bits of up to 16 pixels, bit i of m being padded pixel x + i.
inline void put16(std::uint64_t* words, int x, std::uint64_t m) {
  if (!m) return;
  const int w = x >> 6, off = x & 63;
  words[w] |= m << off;
  if (off > 48) words[w + 1] |= m >> (64 - off);
}

// Integer samples: value >= iso  <=>  value >= ceil(iso).
template <class T>
void classify_row_int(const T* row, int width, long threshold, std::uint64_t* words) {
  int x = 0;
#if defined(__SSE2__)
  if constexpr (sizeof(T) == 1) {
    const __m128i t = _mm_set1_epi8(char(threshold));
    for (; x + 16 <= width; x += 16) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x));
      // max(v, t) == v  <=>  v >= t, unsigned.
      const int m = _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, t), v));
      put16(words, x + 1, std::uint64_t(std::uint32_t(m)));
    }
  } else {
    const __m128i t = _mm_set1_epi16(short(threshold));
    const __m128i zero = _mm_setzero_si128();
    for (; x + 16 <= width; x += 16) {
      const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x));
      const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x + 8));
      // t -sat v == 0  <=>  v >= t, unsigned; packs keeps 0 / -1 per lane.
      const __m128i ia = _mm_cmpeq_epi16(_mm_subs_epu16(t, a), zero);
      const __m128i ib = _mm_cmpeq_epi16(_mm_subs_epu16(t, b), zero);
      const int m = _mm_movemask_epi8(_mm_packs_epi16(ia, ib));
      put16(words, x + 1, std::uint64_t(std::uint32_t(m)));
    }
  }
#endif
  for (; x < width; ++x) {
    if (long(row[x]) >= threshold) words[(x + 1) >> 6] |= std::uint64_t(1) << ((x + 1) & 63);
  }
}

void classify_row_float(const float* row, int width, float threshold, std::uint64_t* words) {
  int x = 0;
#if defined(__SSE2__)
  const __m128 t = _mm_set1_ps(threshold);
  for (; x + 16 <= width; x += 16) {
    __m128i q[4];
    for (int i = 0; i < 4; ++i) {
      q[i] = _mm_castps_si128(_mm_cmpge_ps(_mm_loadu_ps(row + x + 4 * i), t));
    }
    const __m128i lo = _mm_packs_epi32(q[0], q[1]), hi = _mm_packs_epi32(q[2], q[3]);
    const int m = _mm_movemask_epi8(_mm_packs_epi16(lo, hi));
    put16(words, x + 1, std::uint64_t(std::uint32_t(m)));
  }
#endif
  for (; x < width; ++x) {
    if (row[x] >= threshold) words[(x + 1) >> 6] |= std::uint64_t(1) << ((x + 1) & 63);
  }
}

// The smallest float f with double(f) >= iso: float(v) >= it exactly when
// double(v) >= iso, the rule of every other stage.
float float_threshold(double iso) {
  float f = float(iso);
  if (double(f) < iso) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  while (std::isfinite(f) && double(std::nextafter(f, -std::numeric_limits<float>::infinity())) >= iso) {
    f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  }
  return f;
}

}  // namespace

void SliceMask::resize(int padded_width, int padded_height) {
  pw_ = padded_width;
  ph_ = padded_height;
  words_ = (pw_ + 63) / 64 + 1;
  bits_.assign(std::size_t(words_) * ph_, 0);
  any_ = false;
}

void SliceMask::clear(int padded_width, int padded_height) { resize(padded_width, padded_height); }

void SliceMask::classify(const SliceSamples& s, double iso, std::pair<unsigned, unsigned>* range) {
  resize(s.width + 2, s.height + 2);
  // Integer thresholds, clamped to what the type can hold (beyond: all or none in).
  const long max_value = s.type == SliceSamples::Type::U8 ? 255 : 65535;
  const double c = std::ceil(iso);
  const long threshold = c <= 0 ? 0 : c > double(max_value) ? max_value + 1 : long(c);
  const float fthreshold = float_threshold(iso);
  unsigned lo = ~0u, hi = 0;
  auto widen = [&](std::pair<unsigned, unsigned> r) {
    lo = std::min(lo, r.first);
    hi = std::max(hi, r.second);
  };
  for (int y = 0; y < s.height; ++y) {
    std::uint64_t* words = bits_.data() + std::size_t(y + 1) * words_;
    switch (s.type) {
      case SliceSamples::Type::U8: {
        const auto* row = static_cast<const std::uint8_t*>(s.data) + std::size_t(y) * s.width;
        if (threshold <= max_value) classify_row_int(row, s.width, threshold, words);
        if (range) widen(sample_range(row, std::size_t(s.width)));
        break;
      }
      case SliceSamples::Type::U16: {
        const auto* row = static_cast<const std::uint16_t*>(s.data) + std::size_t(y) * s.width;
        if (threshold <= max_value) classify_row_int(row, s.width, threshold, words);
        if (range) widen(sample_range(row, std::size_t(s.width)));
        break;
      }
      case SliceSamples::Type::F32:
        classify_row_float(static_cast<const float*>(s.data) + std::size_t(y) * s.width, s.width,
                           fthreshold, words);
        break;
    }
    for (int w = 0; w < words_ && !any_; ++w) any_ = words[w] != 0;
  }
  if (range) *range = {lo, hi};
}

}  // namespace pinhole::processing::mc
