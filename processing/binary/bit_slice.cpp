#include "binary/bit_slice.hpp"

#include <bit>
#include <cstring>
#include <limits>

namespace pinhole::processing::binary {

namespace {

// Packs 64 flags (bytes of 0 or 1) into a word, flag b to bit b.
std::uint64_t pack(const std::uint8_t* flags) {
  std::uint64_t word = 0;
  for (int k = 0; k < 8; ++k) {
    std::uint64_t v;
    std::memcpy(&v, flags + 8 * k, 8);
    word |= ((v * 0x0102040810204080ULL) >> 56) << (8 * k);
  }
  return word;
}

// The runs of one row, from its words: a run starts or ends where a bit
// differs from the one before it.
void append_runs(const std::uint64_t* row, int words, std::vector<BitSlice::Run>& runs) {
  bool in = false;
  std::int32_t begin = 0;
  for (int i = BitSlice::kFrontBits / 64; i < words; ++i) {
    const std::uint64_t w = row[i];
    for (std::uint64_t toggles = w ^ ((w << 1) | (in ? 1 : 0)); toggles; toggles &= toggles - 1) {
      const std::int32_t x = 64 * i + std::countr_zero(toggles) - BitSlice::kFrontBits;
      if (!in) {
        begin = x;
      } else {
        runs.push_back({begin, x, 0});
      }
      in = !in;
    }
    in = w >> 63;
  }
}

template <typename Pixel>
void classify_rows(const SliceView& slice, std::uint32_t threshold, BitSlice& out) {
  constexpr std::uint32_t kMax = std::numeric_limits<Pixel>::max();
  if (threshold > kMax) return;  // nothing is in
  const auto t = static_cast<Pixel>(threshold);
  const auto* base = static_cast<const unsigned char*>(slice.data);
  const std::size_t stride =
      slice.row_stride_bytes ? slice.row_stride_bytes : slice.width * sizeof(Pixel);
  alignas(64) std::uint8_t flags[64];
  for (int y = 0; y < slice.height; ++y) {
    const auto* row = reinterpret_cast<const Pixel*>(base + y * stride);
    std::uint64_t* bits = out.bits.data() + static_cast<std::size_t>(y) * out.words;
    for (int x0 = 0; x0 < slice.width; x0 += 64) {
      const int n = std::min(64, slice.width - x0);
      if (n == 64) {
        for (int b = 0; b < 64; ++b)
          flags[b] = row[x0 + b] >= t;  // a fixed count: vectorised at -O2
      } else {
        for (int b = 0; b < 64; ++b) flags[b] = b < n && row[x0 + b] >= t;
      }
      bits[(x0 + BitSlice::kFrontBits) / 64] = pack(flags);
    }
    append_runs(bits, out.words, out.runs);
    out.row_begin[y + 1] = static_cast<std::int32_t>(out.runs.size());
  }
}

}  // namespace

void BitSlice::reset(int width_px, int height_px) {
  width = width_px;
  height = height_px;
  // Room for the front word, the row and two voxels of steps past its end,
  // and a last word of zeros for reading a word shifted right.
  words = (kFrontBits + width + 2 + 63) / 64 + 1;
  bits.assign(static_cast<std::size_t>(height) * words, 0);
  row_begin.assign(height + 1, 0);
  runs.clear();
}

void classify(const SliceView& slice, std::uint32_t threshold, BitSlice& out) {
  out.reset(slice.width, slice.height);
  if (slice.bits == 16) {
    classify_rows<std::uint16_t>(slice, threshold, out);
  } else {
    classify_rows<std::uint8_t>(slice, threshold, out);
  }
}

}  // namespace pinhole::processing::binary
