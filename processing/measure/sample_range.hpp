#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace pinhole::processing::mc {

// The smallest and largest of n samples, 16 at a time (std::minmax_element
// compares one pair at a time: a pass over every slice's pixels at intake).
inline std::pair<unsigned, unsigned> sample_range(const std::uint8_t* v, std::size_t n) {
  unsigned lo = 255, hi = 0;
  std::size_t i = 0;
#if defined(__SSE2__)
  if (n >= 16) {
    __m128i mn = _mm_set1_epi8(char(0xff)), mx = _mm_setzero_si128();
    for (; i + 16 <= n; i += 16) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v + i));
      mn = _mm_min_epu8(mn, x);
      mx = _mm_max_epu8(mx, x);
    }
    alignas(16) std::uint8_t a[16], b[16];
    _mm_store_si128(reinterpret_cast<__m128i*>(a), mn);
    _mm_store_si128(reinterpret_cast<__m128i*>(b), mx);
    for (int k = 0; k < 16; ++k) {
      lo = a[k] < lo ? a[k] : lo;
      hi = b[k] > hi ? b[k] : hi;
    }
  }
#endif
  for (; i < n; ++i) {
    lo = v[i] < lo ? v[i] : lo;
    hi = v[i] > hi ? v[i] : hi;
  }
  return {lo, hi};
}

inline std::pair<unsigned, unsigned> sample_range(const std::uint16_t* v, std::size_t n) {
  unsigned lo = 65535, hi = 0;
  std::size_t i = 0;
#if defined(__SSE2__)
  if (n >= 8) {
    // SSE2 has signed 16-bit min/max only: flip the sign bit there and back.
    const __m128i flip = _mm_set1_epi16(short(0x8000));
    __m128i mn = _mm_set1_epi16(0x7fff), mx = _mm_set1_epi16(short(0x8000));
    for (; i + 8 <= n; i += 8) {
      const __m128i x =
          _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(v + i)), flip);
      mn = _mm_min_epi16(mn, x);
      mx = _mm_max_epi16(mx, x);
    }
    alignas(16) std::uint16_t a[8], b[8];
    _mm_store_si128(reinterpret_cast<__m128i*>(a), _mm_xor_si128(mn, flip));
    _mm_store_si128(reinterpret_cast<__m128i*>(b), _mm_xor_si128(mx, flip));
    for (int k = 0; k < 8; ++k) {
      lo = a[k] < lo ? a[k] : lo;
      hi = b[k] > hi ? b[k] : hi;
    }
  }
#endif
  for (; i < n; ++i) {
    lo = v[i] < lo ? v[i] : lo;
    hi = v[i] > hi ? v[i] : hi;
  }
  return {lo, hi};
}

}  // namespace pinhole::processing::mc
