#include "measure/slice_mask.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "runtime/prefetch_ahead.hpp"
#include "measure/sample_range.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define PINHOLE_AVX2_KERNEL 1
#endif

namespace pinhole::processing::mc {
namespace {

// A row is classified in two steps: a kernel turns each whole chunk of 64
// samples into one word of in-bits (bit i: sample i >= the threshold), then
// the words are shifted into the padded row (pixel x is bit x + 1). Every
// word is written, so nothing is cleared first. Classification is the
// largest per-slice cost of the measurer, so 8-bit slices have an AVX2
// kernel besides the SSE2 baseline, chosen once at run time, which does both
// steps for a whole slice in one pass.

// The running min and max of 8-bit samples, lane by lane (32 lanes: the
// widest kernel's), reduced once per slice.
struct ByteRange {
  alignas(32) std::array<std::uint8_t, 32> mn;
  alignas(32) std::array<std::uint8_t, 32> mx;
  unsigned lo = ~0u, hi = 0;  // the scalar tails' samples
  ByteRange() { mn.fill(0xff), mx.fill(0); }
  void add(unsigned v) { lo = std::min(lo, v), hi = std::max(hi, v); }
  std::pair<unsigned, unsigned> result() const {
    unsigned l = lo, h = hi;
    for (int k = 0; k < 32; ++k) {
      if (mn[std::size_t(k)] <= mx[std::size_t(k)]) {  // a lane never loaded stays at (255, 0)
        l = std::min(l, unsigned(mn[std::size_t(k)]));
        h = std::max(h, unsigned(mx[std::size_t(k)]));
      }
    }
    return {l, h};
  }
};

template <bool Range>
void chunk_bits_u8_sse2(const std::uint8_t* row, int chunks, std::uint8_t threshold,
                        std::uint64_t* out, ByteRange& r, const void* slice_end) {
#if defined(__SSE2__)
  const __m128i t = _mm_set1_epi8(char(threshold));
  __m128i mn = _mm_load_si128(reinterpret_cast<const __m128i*>(r.mn.data()));
  __m128i mx = _mm_load_si128(reinterpret_cast<const __m128i*>(r.mx.data()));
  for (int c = 0; c < chunks; ++c) {
    const std::uint8_t* p = row + 64 * c;
    runtime::prefetch_ahead(p, slice_end);
    std::uint64_t m = 0;
    for (int k = 0; k < 4; ++k) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * k));
      // max(v, t) == v  <=>  v >= t, unsigned.
      m |= std::uint64_t(std::uint32_t(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, t), v)))) << (16 * k);
      if constexpr (Range) mn = _mm_min_epu8(mn, v), mx = _mm_max_epu8(mx, v);
    }
    out[c] = m;
  }
  _mm_store_si128(reinterpret_cast<__m128i*>(r.mn.data()), mn);
  _mm_store_si128(reinterpret_cast<__m128i*>(r.mx.data()), mx);
#else
  for (int c = 0; c < chunks; ++c) {
    std::uint64_t m = 0;
    for (int i = 0; i < 64; ++i) {
      const std::uint8_t v = row[64 * c + i];
      if (v >= threshold) m |= std::uint64_t(1) << i;
      if constexpr (Range) r.add(v);
    }
    out[c] = m;
  }
#endif
}

#if defined(PINHOLE_AVX2_KERNEL)
// A whole 8-bit slice in one pass: each row's chunks classified, shifted
// into the padded row (pixel x is bit x + 1) and its span found as each word
// is made, with no second pass over the words (assemble_row()'s work, done
// while the next chunk's load is in flight: this kernel is bound by memory;
// the step is written out here, as a helper shared with assemble_row() it
// measured 4 % slower on bead-140).
// Returns the padded rows holding in-pixels. none_in: every word 0, the range still read.
template <bool Range>
__attribute__((target("avx2"))) SliceMask::Span classify_u8_avx2(
    const std::uint8_t* pixels, int width, int height, std::uint8_t threshold, bool none_in,
    std::uint64_t* bits, int words_per_row, SliceMask::Span* spans, ByteRange& r) {
  const int chunks = width / 64, tail_begin = 64 * chunks;
  const std::uint64_t keep = none_in ? 0 : ~std::uint64_t(0);
  const __m256i t = _mm256_set1_epi8(char(threshold));
  __m256i mn = _mm256_load_si256(reinterpret_cast<const __m256i*>(r.mn.data()));
  __m256i mx = _mm256_load_si256(reinterpret_cast<const __m256i*>(r.mx.data()));
  SliceMask::Span rows;
  const std::uint8_t* slice_end = pixels + std::size_t(width) * std::size_t(height);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = pixels + std::size_t(y) * std::size_t(width);
    std::uint64_t* words = bits + std::size_t(y + 1) * std::size_t(words_per_row);
    std::uint64_t carry = 0;  // the previous chunk's last bit: this word's bit 0
    int first = chunks + 1, end = 0;
    for (int c = 0; c < chunks; ++c) {
      runtime::prefetch_ahead(row + 64 * c, slice_end);
      const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 64 * c));
      const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 64 * c + 32));
      // max(v, t) == v  <=>  v >= t, unsigned.
      const std::uint32_t ma =
          std::uint32_t(_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(a, t), a)));
      const std::uint32_t mb =
          std::uint32_t(_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(b, t), b)));
      const std::uint64_t m = (std::uint64_t(ma) | (std::uint64_t(mb) << 32)) & keep;
      if constexpr (Range) {
        mn = _mm256_min_epu8(mn, _mm256_min_epu8(a, b));
        mx = _mm256_max_epu8(mx, _mm256_max_epu8(a, b));
      }
      const std::uint64_t word = (m << 1) | carry;
      carry = m >> 63;
      words[c] = word;
      if (word) first = std::min(first, c), end = c + 1;  // a branch: most words of most rows are 0
    }
    std::uint64_t tail = 0;  // fewer than 64 bits: nothing carries out of it
    for (int x = tail_begin; x < width; ++x) {
      tail |= std::uint64_t(row[x] >= threshold) << (x - tail_begin);
      if constexpr (Range) r.add(row[x]);
    }
    const std::uint64_t word = ((tail & keep) << 1) | carry;
    words[chunks] = word;
    if (word) first = std::min(first, chunks), end = chunks + 1;
    spans[y + 1] = first < end ? SliceMask::Span{first, end} : SliceMask::Span{};
    if (first < end) rows = rows.cover({y + 1, y + 2});
  }
  _mm256_store_si256(reinterpret_cast<__m256i*>(r.mn.data()), mn);
  _mm256_store_si256(reinterpret_cast<__m256i*>(r.mx.data()), mx);
  return rows;
}

// PINHOLE_NO_AVX2=1 in the environment keeps the SSE2 baseline (so its
// tests run on a machine with AVX2 too).
bool cpu_has_avx2() {
  static const bool has = [] {
    const char* off = std::getenv("PINHOLE_NO_AVX2");
    if (off && *off && std::strcmp(off, "0") != 0) return false;
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
}
#endif

void chunk_bits(const std::uint16_t* row, int chunks, std::uint16_t threshold, std::uint64_t* out,
                const void* slice_end) {
  for (int c = 0; c < chunks; ++c) {
    const std::uint16_t* p = row + 64 * c;
    runtime::prefetch_ahead(p, slice_end);
    runtime::prefetch_ahead(p + 32, slice_end);
    std::uint64_t m = 0;
#if defined(__SSE2__)
    const __m128i t = _mm_set1_epi16(short(threshold)), zero = _mm_setzero_si128();
    for (int k = 0; k < 4; ++k) {
      const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * k));
      const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * k + 8));
      // t -sat v == 0  <=>  v >= t, unsigned; packs keeps 0 / -1 per lane.
      const __m128i ia = _mm_cmpeq_epi16(_mm_subs_epu16(t, a), zero);
      const __m128i ib = _mm_cmpeq_epi16(_mm_subs_epu16(t, b), zero);
      m |= std::uint64_t(std::uint32_t(_mm_movemask_epi8(_mm_packs_epi16(ia, ib)))) << (16 * k);
    }
#else
    for (int i = 0; i < 64; ++i) m |= std::uint64_t(p[i] >= threshold) << i;
#endif
    out[c] = m;
  }
}

void chunk_bits(const float* row, int chunks, float threshold, std::uint64_t* out) {
  for (int c = 0; c < chunks; ++c) {
    const float* p = row + 64 * c;
    std::uint64_t m = 0;
#if defined(__SSE2__)
    const __m128 t = _mm_set1_ps(threshold);
    for (int k = 0; k < 4; ++k) {
      __m128i q[4];
      for (int i = 0; i < 4; ++i) q[i] = _mm_castps_si128(_mm_cmpge_ps(_mm_loadu_ps(p + 16 * k + 4 * i), t));
      const __m128i lo = _mm_packs_epi32(q[0], q[1]), hi = _mm_packs_epi32(q[2], q[3]);
      m |= std::uint64_t(std::uint32_t(_mm_movemask_epi8(_mm_packs_epi16(lo, hi)))) << (16 * k);
    }
#else
    for (int i = 0; i < 64; ++i) m |= std::uint64_t(p[i] >= threshold) << i;
#endif
    out[c] = m;
  }
}

// The chunks' bits (in place in words[0, chunks)) and the tail's, into the
// padded row, words [0, chunks]; returns the span of words holding in-bits.
// The words beyond stay 0 (SliceMask::resize()).
SliceMask::Span assemble_row(std::uint64_t* words, int chunks, std::uint64_t tail, bool none_in) {
  std::uint64_t carry = 0;  // the previous chunk's last bit: this word's bit 0
  int first = chunks + 1, end = 0;
  for (int w = 0; w <= chunks; ++w) {
    const std::uint64_t m = none_in ? 0 : w < chunks ? words[w] : tail;
    const std::uint64_t word = (m << 1) | carry;
    carry = m >> 63;  // the tail has fewer than 64 bits: nothing carries out of it
    words[w] = word;
    if (word) {  // a branch, not a chain of shifts: most words of most rows are 0
      first = std::min(first, w), end = w + 1;
    }
  }
  return first < end ? SliceMask::Span{first, end} : SliceMask::Span{};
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
  rows_ = {};
  if (padded_width == pw_ && padded_height == ph_) return;
  // A new shape: everything 0. The same shape again: the storage as it is,
  // since classify() rewrites every word and span that can be non-zero (the
  // inner rows' words up to the last pixel's); the ring rows and the words
  // beyond stay 0.
  pw_ = padded_width;
  ph_ = padded_height;
  words_ = (pw_ + 63) / 64 + 1;
  bits_.assign(std::size_t(words_) * ph_, 0);
  spans_.assign(std::size_t(ph_), Span{});
}

void SliceMask::clear(int padded_width, int padded_height) {
  resize(padded_width, padded_height);
  std::fill(bits_.begin(), bits_.end(), 0);
  std::fill(spans_.begin(), spans_.end(), Span{});
}

void SliceMask::classify(const SliceSamples& s, double iso, std::pair<unsigned, unsigned>* range) {
  resize(s.width + 2, s.height + 2);
  // Integer thresholds, clamped to what the type can hold (beyond: none in).
  const long max_value = s.type == SliceSamples::Type::U8 ? 255 : 65535;
  const double c = std::ceil(iso);
  const long threshold = c <= 0 ? 0 : c > double(max_value) ? max_value + 1 : long(c);
  const bool none_in = s.type != SliceSamples::Type::F32 && threshold > max_value;
  const float fthreshold = float_threshold(iso);
  const int chunks = s.width / 64, tail_begin = 64 * chunks;
  ByteRange bytes;
  const std::size_t sample_bytes = s.type == SliceSamples::Type::U8    ? 1
                                   : s.type == SliceSamples::Type::U16 ? 2
                                                                       : 4;
  const void* slice_end = static_cast<const char*>(s.data) +
                          sample_bytes * std::size_t(s.width) * std::size_t(s.height);
#if defined(PINHOLE_AVX2_KERNEL)
  if (s.type == SliceSamples::Type::U8 && cpu_has_avx2()) {
    const auto* pixels = static_cast<const std::uint8_t*>(s.data);
    const auto t = std::uint8_t(std::min(threshold, 255L));
    rows_ = range ? classify_u8_avx2<true>(pixels, s.width, s.height, t, none_in, bits_.data(),
                                           words_, spans_.data(), bytes)
                  : classify_u8_avx2<false>(pixels, s.width, s.height, t, none_in, bits_.data(),
                                            words_, spans_.data(), bytes);
    if (range) *range = bytes.result();
    return;
  }
#endif
  std::pair<unsigned, unsigned> wide{~0u, 0};  // 16-bit samples
  for (int y = 0; y < s.height; ++y) {
    std::uint64_t* words = bits_.data() + std::size_t(y + 1) * words_;
    std::uint64_t tail = 0;
    auto tail_bits = [&](const auto* row, auto t) {
      for (int x = tail_begin; x < s.width; ++x) tail |= std::uint64_t(row[x] >= t) << (x - tail_begin);
    };
    const std::size_t offset = std::size_t(y) * s.width;
    switch (s.type) {
      case SliceSamples::Type::U8: {
        const auto* row = static_cast<const std::uint8_t*>(s.data) + offset;
        const auto t = std::uint8_t(std::min(threshold, 255L));
        if (range) {
          chunk_bits_u8_sse2<true>(row, chunks, t, words, bytes, slice_end);
          for (int x = tail_begin; x < s.width; ++x) bytes.add(row[x]);
        } else {
          chunk_bits_u8_sse2<false>(row, chunks, t, words, bytes, slice_end);
        }
        tail_bits(row, t);
        break;
      }
      case SliceSamples::Type::U16: {
        const auto* row = static_cast<const std::uint16_t*>(s.data) + offset;
        const auto t = std::uint16_t(std::min(threshold, 65535L));
        chunk_bits(row, chunks, t, words, slice_end);
        tail_bits(row, t);
        if (range) {  // while the row is in the cache
          const auto [lo, hi] = sample_range(row, std::size_t(s.width));
          wide = {std::min(wide.first, lo), std::max(wide.second, hi)};
        }
        break;
      }
      case SliceSamples::Type::F32: {
        const auto* row = static_cast<const float*>(s.data) + offset;
        chunk_bits(row, chunks, fthreshold, words);
        tail_bits(row, fthreshold);
        break;
      }
    }
    spans_[std::size_t(y) + 1] = assemble_row(words, chunks, tail, none_in);
    if (!spans_[std::size_t(y) + 1].empty()) rows_ = rows_.cover({y + 1, y + 2});
  }
  if (range) *range = s.type == SliceSamples::Type::U8 ? bytes.result() : wide;
}

}  // namespace pinhole::processing::mc
