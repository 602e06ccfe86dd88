#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace pinhole::processing::runtime {

// A slice's pixels are read one 256 KB slice at a time, between slabs'
// arithmetic, so the hardware's prefetcher starts anew at every slice and
// falls short of the memory's bandwidth. The passes that stream a slice (its
// classification, its copy) ask for the bytes kPrefetchAhead beyond their
// reads, within the slice: 16 KB measured fastest on bead-140 (8 KB -9 %,
// 16 KB -10 %, 32 KB no better; docs/performance.md, 24 Dec 2026, session 13).
inline constexpr std::ptrdiff_t kPrefetchAhead = 16384;

// Asks for the line kPrefetchAhead beyond p, when it is still before end.
inline void prefetch_ahead(const void* p, const void* end) {
  const char* ahead = static_cast<const char*>(p) + kPrefetchAhead;
  if (ahead < static_cast<const char*>(end)) __builtin_prefetch(ahead, 0, 3);
}

// memcpy of a slice's bytes, in 4 KB pieces, each after asking for the lines
// kPrefetchAhead beyond it (within [src, src_end)).
inline void copy_prefetching(std::uint8_t* dst, const std::uint8_t* src, std::size_t bytes,
                             const std::uint8_t* src_end) {
  constexpr std::size_t kPiece = 4096, kLine = 64;
  for (std::size_t b = 0; b < bytes; b += kPiece) {
    const std::size_t n = bytes - b < kPiece ? bytes - b : kPiece;
    for (std::size_t k = 0; k < n; k += kLine) prefetch_ahead(src + b + k, src_end);
    std::memcpy(dst + b, src + b, n);
  }
}

}  // namespace pinhole::processing::runtime
