#pragma once

// One slice as a StackFilter reads it: the samples where the caller already
// keeps them (8 or 16 bit, or float; row-major, tightly packed), not a copy,
// plus a few samples read as other values (the clip restoration's estimates
// for the voxels at the top of the range). The caller keeps the samples alive
// until the filter releases the slice (StackFilter::take_released()): a
// filter that reads its inputs again later then holds nothing of its own for
// them.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace pinhole::processing::filters {

struct SliceInput {
  enum class Type : std::uint8_t { U8, U16, F32 };
  Type type = Type::F32;
  // (pixel y * width + x, value), pixels increasing: the sample there reads
  // value. Sparse: a linear filter adds weight * (value - sample) instead of
  // being handed a restored copy of the slice.
  std::vector<std::pair<std::uint32_t, float>> replaced;

  // The caller's samples (8 or 16 bit), borrowed.
  static SliceInput view(int bits, const void* samples) {
    SliceInput in;
    in.type = bits == 8 ? Type::U8 : Type::U16;
    in.borrowed_ = samples;
    return in;
  }
  // Float samples the filter keeps with the slice (tests; arbitrary values).
  static SliceInput owning(std::vector<float> values) {
    SliceInput in;
    in.type = Type::F32;
    in.owned_ = std::move(values);
    return in;
  }
  const void* samples() const { return type == Type::F32 ? static_cast<const void*>(owned_.data()) : borrowed_; }
  float sample(std::size_t p) const {
    switch (type) {
      case Type::U8: return float(static_cast<const std::uint8_t*>(borrowed_)[p]);
      case Type::U16: return float(static_cast<const std::uint16_t*>(borrowed_)[p]);
      case Type::F32: break;
    }
    return owned_[p];
  }
  // The n samples as floats, the replaced ones replaced.
  void to_floats(float* out, std::size_t n) const {
    for (std::size_t p = 0; p < n; ++p) out[p] = sample(p);
    for (const auto& [at, value] : replaced) out[at] = value;
  }
  // Forgets the samples (the filter no longer reads them).
  void release() {
    borrowed_ = nullptr;
    std::vector<float>().swap(owned_);
    decltype(replaced)().swap(replaced);
  }
  bool held() const { return type == Type::F32 ? !owned_.empty() : borrowed_ != nullptr; }

 private:
  const void* borrowed_ = nullptr;
  std::vector<float> owned_;
};

}  // namespace pinhole::processing::filters
