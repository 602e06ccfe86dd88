#pragma once

// Stage A, intake: push() validates a slice, records its z (times the axial
// scale) and keeps a compact copy of its pixels, prefiltered (2-D median) if
// asked: everything downstream, the auto iso included, sees the filtered
// data. Or it keeps the caller's pixels themselves, with their owner, when
// handed one. A slice that must wait (for an auto iso, or for a neighbour)
// goes to the SliceStore instead, when there is one, and is read back once it
// can be used.

#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "measure/slice_record.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "pinhole/processing/slice.hpp"
#include "pinhole/processing/slice_store.hpp"
#include "runtime/spare_buffers.hpp"

namespace pinhole::processing::mc {

class SliceIntake {
 public:
  SliceIntake(SliceTable& slices, const MeasureSettings& settings, std::unique_ptr<SliceStore> store);

  // Throws std::invalid_argument, naming the slice, unless slice k fits the
  // grid and the slices pushed so far (z increasing with grid index).
  void check(int k, double z_um, const SliceView& v) const;
  // Slice k's pixels into its record (Held): shared when the caller hands
  // them over tightly packed (and no 2-D median is asked for), else copied.
  void keep(int k, double z_um, const SliceView& v, std::shared_ptr<const void> owner);

  SliceStore* store() const { return store_.get(); }
  std::unique_ptr<SliceStore> let_go_of_store() { return std::move(store_); }
  // Slice k to the store (Stored), its pixels kept here too when keep_pixels.
  void to_store(int k, bool keep_pixels);
  // Slice k back from the store (Held), kept as keep() keeps a copy.
  void restore(int k);
  // Slice k's samples as kept (after a 2-D median): here, or read back from
  // the store into a buffer of their own.
  ReadSlice held_samples(int k) const;
  void drop_pixels(SliceRecord& rec);

  // The smallest and largest sample seen: of the slices kept so far, and of
  // those whose range their classification found (add_range()).
  void add_range(std::pair<double, double> range) {
    data_min_ = std::min(data_min_, range.first);
    data_max_ = std::max(data_max_, range.second);
  }
  std::pair<double, double> range_of(int k) const;
  double data_min() const { return data_min_; }
  double data_max() const { return data_max_; }

  // Buffers kept for reuse: at least this many (the parallel mode's slices
  // are released later).
  void keep_spares(std::size_t n) {
    spare8_.keep(n);
    spare16_.keep(n);
  }

 private:
  template <class T>
  void copy_in(const SliceView& v, runtime::SliceBuffer<T>& buffer, runtime::SpareBuffers<T>& spare);
  // A slice back from the store as pushed, not as kept (slice_store.hpp).
  bool median_again() const;

  SliceTable& slices_;
  const MeasureSettings& settings_;
  std::unique_ptr<SliceStore> store_;  // where slices that wait go; null: they wait here
  runtime::SpareBuffers<std::uint8_t> spare8_;
  runtime::SpareBuffers<std::uint16_t> spare16_;
  std::vector<std::uint8_t> store_buffer_;  // restore()'s, for the 2-D median
  double data_min_ = std::numeric_limits<double>::infinity();
  double data_max_ = -std::numeric_limits<double>::infinity();
};

}  // namespace pinhole::processing::mc
