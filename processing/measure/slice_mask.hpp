#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "measure/slice_samples.hpp"

namespace pinhole::processing::mc {

// The in/out classification (in = value >= iso) of one padded slice, one bit
// per pixel, 64 pixels a word: bit x of row y's words is padded pixel (x, y).
// The padding ring is always out. Stages downstream work a word at a time:
// the labeller finds runs with bit scans, the polygoniser finds the cubes
// with both in- and out-corners with a few word operations per 64 cubes, so
// empty and solid stretches of a slice cost almost nothing.
class SliceMask {
 public:
  // Words [first, end) of a row: the ones that hold its in-bits (first ==
  // end when it has none), so the stages can skip the empty rest of a row.
  // (Also a range of rows: rows_in().)
  struct Span {
    int first = 0, end = 0;
    bool empty() const { return first >= end; }
    // The smallest span holding both (an empty one adds nothing).
    Span cover(Span other) const {
      if (other.empty()) return *this;
      if (empty()) return other;
      return {first < other.first ? first : other.first, end > other.end ? end : other.end};
    }
  };

  // Classifies samples (not virtual) against iso; reuses this mask's storage.
  // range, when given, receives the smallest and largest sample (integer
  // samples only), found row by row while each row is in the cache.
  void classify(const SliceSamples& samples, double iso, std::pair<unsigned, unsigned>* range = nullptr);
  // A mask with no in-pixel (the virtual slices beyond the stack).
  void clear(int padded_width, int padded_height);

  int padded_width() const { return pw_; }
  int padded_height() const { return ph_; }
  int words_per_row() const { return words_; }
  const std::uint64_t* row(int y) const { return bits_.data() + std::size_t(y) * words_; }
  bool in(int x, int y) const { return (row(y)[x >> 6] >> (x & 63)) & 1; }
  bool any() const { return !rows_.empty(); }
  // The padded rows [first, end) that hold in-pixels (empty without any):
  // the stages pass over the rows outside at once.
  Span rows_in() const { return rows_; }
  Span span(int y) const { return spans_[std::size_t(y)]; }
  std::size_t storage_bytes() const {
    return bits_.capacity() * sizeof(std::uint64_t) + spans_.capacity() * sizeof(Span);
  }

 private:
  void resize(int padded_width, int padded_height);

  int pw_ = 0, ph_ = 0, words_ = 0;
  Span rows_{};  // rows_in()
  // One spare word per row beyond the padded width (always 0), so that a
  // cube's +x corner bit can be read from the next word without a bounds test.
  std::vector<std::uint64_t> bits_;
  std::vector<Span> spans_;  // one per padded row
};

}  // namespace pinhole::processing::mc
