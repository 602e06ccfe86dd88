#pragma once

// Where a StreamingMeasurer keeps the slices it cannot measure yet.
//
// With `iso: auto` a slice can only be measured once the level is known, and
// the level needs every sample slice (MeasureSettings::auto_iso_stride): in a
// single-pass scan, every slice up to the last. And a slice is measured with
// its neighbours: in a multi-pass scan pass 1 waits for pass 2. Without a
// store such slices wait in memory, so memory grows with the slice count.
// With one, the measurer hands each to the store as it arrives, keeps nothing
// of it, and reads it back once it can be used: when the level resolves (one
// slice at a time in z order: the level's own passes, then the measurement)
// and a neighbour is present. Its memory stays a few slices whatever the slice
// count, and the numbers are the same bits as without a store.

#include <cstddef>
#include <filesystem>
#include <memory>

#include "pinhole/processing/slice.hpp"

namespace pinhole::processing {

class SliceStore {
 public:
  virtual ~SliceStore() = default;
  // Slice k as the measurer keeps it (after its 2-D median, if it has one;
  // any row stride). Called at most once per slice, from the thread calling
  // push(). Throws std::runtime_error when it cannot keep it.
  virtual void keep(int k, const SliceView& slice) = 0;
  // Slice k's samples back into out, tightly packed (width * height samples of
  // the pushed bit depth: `bytes` of them). Throws std::runtime_error on failure.
  virtual void load(int k, void* out, std::size_t bytes) = 0;
  // True when load() gives back the slice as it was pushed instead, whatever
  // keep() was handed (a store that reads the stack file itself): the
  // measurer then applies its 2-D median again.
  virtual bool loads_pushed_slices() const { return false; }
  // A second, empty store of the same kind, or null. With one, a single pass
  // with gaussian-3d and an auto iso smooths its slices as they come and
  // keeps them there as floats (an opaque "8-bit" slice four times as wide):
  // once the level is known only the step pass and the measurement are left,
  // not two smoothings of the stack (streaming_measurer.cpp, "live").
  virtual std::unique_ptr<SliceStore> another() const { return nullptr; }
  // `bytes` of slice k from byte `offset` of its packed samples (the rows the
  // step pass reads of a smoothed slice, not the whole of it). A store that
  // gives another() must load parts; the default refuses (std::logic_error).
  virtual void load_part(int k, std::size_t offset, void* out, std::size_t bytes);
};

// A store on disk: one unlinked temporary file in `directory` (removed by the
// system when the store goes, even after a crash), slice k at k times the slice
// size. Throws std::runtime_error when the directory takes no file; a write
// that finds the disk full throws DiskFull (disk_full.hpp).
std::unique_ptr<SliceStore> make_spill_store(const std::filesystem::path& directory);

}  // namespace pinhole::processing
