#include "measure/slice_mask.hpp"

#include "measure/sample_range.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace pinhole::processing::mc {
namespace {

// A row is classified 64 samples at a time into one whole mask word: no
// read-modify-write of the words, and the row's running min and max (8-bit)
// taken from the same loads.
template <class T>
struct Threshold {
  double scalar = 0;  // v >= scalar, exactly the rule of the vector compare
#if defined(__SSE2__)
  __m128i vi{};       // integer samples
  __m128 vf{};        // float samples
#endif
};

struct RunningRange {
#if defined(__SSE2__)
  __m128i mn = _mm_set1_epi8(char(0xff)), mx = _mm_setzero_si128();
#endif
  unsigned lo = ~0u, hi = 0;
  void add(unsigned v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void finish() {
#if defined(__SSE2__)
    alignas(16) std::uint8_t a[16], b[16];
    _mm_store_si128(reinterpret_cast<__m128i*>(a), mn);
    _mm_store_si128(reinterpret_cast<__m128i*>(b), mx);
    for (int k = 0; k < 16; ++k) {
      if (a[k] <= b[k]) add(a[k]), add(b[k]);  // lanes never loaded stay at (255, 0)
    }
#endif
  }
};

// Bit i: p[i] >= the threshold, for i < 64. Range: p's min and max into r.
template <bool Range, class T>
inline std::uint64_t in_bits64(const T* p, const Threshold<T>& t, RunningRange& r) {
  std::uint64_t m = 0;
#if defined(__SSE2__)
  for (int k = 0; k < 4; ++k) {
    int bits16 = 0;
    if constexpr (sizeof(T) == 1) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * k));
      // max(v, t) == v  <=>  v >= t, unsigned.
      bits16 = _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, t.vi), v));
      if constexpr (Range) {
        r.mn = _mm_min_epu8(r.mn, v);
        r.mx = _mm_max_epu8(r.mx, v);
      }
    } else if constexpr (std::is_same_v<T, std::uint16_t>) {
      const __m128i zero = _mm_setzero_si128();
      const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * k));
      const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * k + 8));
      // t -sat v == 0  <=>  v >= t, unsigned; packs keeps 0 / -1 per lane.
      const __m128i ia = _mm_cmpeq_epi16(_mm_subs_epu16(t.vi, a), zero);
      const __m128i ib = _mm_cmpeq_epi16(_mm_subs_epu16(t.vi, b), zero);
      bits16 = _mm_movemask_epi8(_mm_packs_epi16(ia, ib));
    } else {
      static_assert(!Range, "float slices carry no range");
      __m128i q[4];
      for (int i = 0; i < 4; ++i) {
        q[i] = _mm_castps_si128(_mm_cmpge_ps(_mm_loadu_ps(p + 16 * k + 4 * i), t.vf));
      }
      bits16 = _mm_movemask_epi8(_mm_packs_epi16(_mm_packs_epi32(q[0], q[1]), _mm_packs_epi32(q[2], q[3])));
    }
    m |= std::uint64_t(std::uint32_t(bits16)) << (16 * k);
  }
#else
  for (int i = 0; i < 64; ++i) {
    if (double(p[i]) >= t.scalar) m |= std::uint64_t(1) << i;
    if constexpr (Range) r.add(unsigned(p[i]));
  }
#endif
  return m;
}

// One row of samples into one padded mask row (pixel x is bit x + 1; every
// word written: the ring bits and the spare word are 0). none_in: the
// threshold is beyond the type, no sample is in. Returns the span of words
// holding in-bits, [first, end), empty as (0, 0).
template <bool Range, class T>
SliceMask::Span classify_row(const T* row, int width, const Threshold<T>& t, bool none_in,
                             std::uint64_t* words, int word_count, RunningRange& r) {
  SliceMask::Span span{word_count, 0};
  std::uint64_t carry = 0;  // the previous 64 samples' last bit: this word's bit 0
  int x = 0, w = 0;
  auto put = [&](std::uint64_t m) {
    if (none_in) m = 0;
    const std::uint64_t word = (m << 1) | carry;
    carry = m >> 63;
    words[w] = word;
    if (word) {
      span.first = std::min(span.first, w);
      span.end = w + 1;
    }
    ++w;
  };
  for (; x + 64 <= width; x += 64) put(in_bits64<Range>(row + x, t, r));
  std::uint64_t tail = 0;  // fewer than 64 samples: nothing carries out of it
  for (int i = 0; x + i < width; ++i) {
    if (double(row[x + i]) >= t.scalar) tail |= std::uint64_t(1) << i;
    if constexpr (Range) r.add(unsigned(row[x + i]));
  }
  put(tail);
  for (; w < word_count; ++w) words[w] = 0;
  return span.first < span.end ? span : SliceMask::Span{};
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

// Every inner row; Range: the samples' min and max into r (8-bit: from the
// classifying loads; 16-bit: a second look at each row while it is in the cache).
template <bool Range, class T>
void classify_rows(const SliceSamples& s, const Threshold<T>& t, bool none_in, std::uint64_t* bits,
                   int words, std::vector<SliceMask::Span>& spans, RunningRange& r) {
  constexpr bool fused = Range && sizeof(T) == 1;
  for (int y = 0; y < s.height; ++y) {
    const T* row = static_cast<const T*>(s.data) + std::size_t(y) * s.width;
    std::uint64_t* out = bits + std::size_t(y + 1) * words;
    spans[std::size_t(y) + 1] = classify_row<fused>(row, s.width, t, none_in, out, words, r);
    if constexpr (Range && !fused) {
      const auto [lo, hi] = sample_range(row, std::size_t(s.width));
      r.add(lo);
      r.add(hi);
    }
  }
  if constexpr (fused) r.finish();
}

}  // namespace

void SliceMask::resize(int padded_width, int padded_height) {
  pw_ = padded_width;
  ph_ = padded_height;
  words_ = (pw_ + 63) / 64 + 1;
  // Storage reused as is: classify() writes every word of the inner rows.
  bits_.resize(std::size_t(words_) * ph_);
  std::fill_n(bits_.begin(), words_, 0);
  std::fill_n(bits_.end() - words_, words_, 0);
  spans_.assign(std::size_t(ph_), Span{});
  any_ = false;
}

void SliceMask::clear(int padded_width, int padded_height) {
  resize(padded_width, padded_height);
  std::fill(bits_.begin(), bits_.end(), 0);
}

void SliceMask::classify(const SliceSamples& s, double iso, std::pair<unsigned, unsigned>* range) {
  resize(s.width + 2, s.height + 2);
  // Integer thresholds, clamped to what the type can hold (beyond: none in).
  const long max_value = s.type == SliceSamples::Type::U8 ? 255 : 65535;
  const double c = std::ceil(iso);
  const long threshold = c <= 0 ? 0 : c > double(max_value) ? max_value + 1 : long(c);
  const bool none_in = s.type != SliceSamples::Type::F32 && threshold > max_value;
  RunningRange r;
  switch (s.type) {
    case SliceSamples::Type::U8: {
      Threshold<std::uint8_t> t{double(threshold)};
#if defined(__SSE2__)
      t.vi = _mm_set1_epi8(char(threshold));
#endif
      if (range) {
        classify_rows<true>(s, t, none_in, bits_.data(), words_, spans_, r);
      } else {
        classify_rows<false>(s, t, none_in, bits_.data(), words_, spans_, r);
      }
      break;
    }
    case SliceSamples::Type::U16: {
      Threshold<std::uint16_t> t{double(threshold)};
#if defined(__SSE2__)
      t.vi = _mm_set1_epi16(short(threshold));
#endif
      if (range) {
        classify_rows<true>(s, t, none_in, bits_.data(), words_, spans_, r);
      } else {
        classify_rows<false>(s, t, none_in, bits_.data(), words_, spans_, r);
      }
      break;
    }
    case SliceSamples::Type::F32: {
      const float f = float_threshold(iso);
      Threshold<float> t{double(f)};
#if defined(__SSE2__)
      t.vf = _mm_set1_ps(f);
#endif
      classify_rows<false>(s, t, none_in, bits_.data(), words_, spans_, r);
      break;
    }
  }
  for (const Span& sp : spans_) any_ = any_ || sp.first < sp.end;
  if (range) *range = {r.lo, r.hi};
}

}  // namespace pinhole::processing::mc
