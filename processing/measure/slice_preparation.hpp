#pragma once

// Stage B, slice preparation: once the iso-level is known and a slab needs
// the slice, its pixels, read as if padded by one background pixel all round
// (slice_samples.hpp), are classified into a bit mask (in = value >= iso,
// slice_mask.hpp) and labelled into 2-D components, run by run
// (slice_labels.hpp). The virtual slices below index 0 and above depth-1 are
// pure background.

#include <cstddef>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "measure/slice_labels.hpp"
#include "measure/slice_mask.hpp"
#include "measure/slice_samples.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "runtime/buffer_reserve.hpp"
#include "runtime/worker_pool.hpp"

namespace pinhole::processing::mc {

// A slice once classified and labelled. Its samples stay where they are
// (SliceRecord), read in padded coordinates through samples.
struct PreparedSlice {
  SliceSamples samples;
  SliceMask in;
  // The mask the slabs read: `in`, or, for a chunk's inner slices, a scratch
  // mask of the thread that runs the chunk (null once its task is done).
  const SliceMask* mask = &in;
  SliceLabels labels;
  std::optional<std::pair<unsigned, unsigned>> range;  // of the samples, when asked for
  int home = 0;  // parallel mode: the thread slot that took it (BufferReserve)

  std::size_t storage_bytes() const { return in.storage_bytes() + labels.storage_bytes(); }
};

// Classifies and labels `samples` into p, with `mask` as its mask (p.in, or a
// scratch mask); finds the samples' range on the way when find_range. Reads
// nothing else, so any thread may run it.
void prepare_slice(const SliceSamples& samples, double iso, AmbiguityMode ambiguity, bool find_range,
                   PreparedSlice& p, SliceMask& mask);

// The preparation every virtual slice shares: all padding.
std::unique_ptr<PreparedSlice> prepare_virtual_slice(const SliceSamples& padding, int padded_width,
                                                     int padded_height, double iso, AmbiguityMode ambiguity);

// Prepared slices are recycled once released: their masks and run lists keep
// their capacity, so steady-state streaming allocates nothing there. One
// thread keeps its few here. The parallel mode's, a few dozen in flight, are
// taken by the thread that runs their task, from the workers' reserve
// (MeasureWorkers), and go back there for that thread once released.
class PreparedSliceBuffers {
 public:
  explicit PreparedSliceBuffers(std::size_t kept) : kept_(kept) {}
  // The parallel mode: up to `kept` of one thread's, the rest to `reserve`.
  void go_parallel(std::size_t kept, runtime::BufferReserve<PreparedSlice>& reserve) {
    kept_ = kept;
    reserve_ = &reserve;
  }
  std::unique_ptr<PreparedSlice> take();
  // One in flight in the parallel mode goes back to the reserve.
  void give_back(std::unique_ptr<PreparedSlice> p, bool parallel);

 private:
  std::vector<std::unique_ptr<PreparedSlice>> spare_;
  std::size_t kept_;
  runtime::BufferReserve<PreparedSlice>* reserve_ = nullptr;
};

// A buffer from a reserve for the thread that calls (a task's), tagged with
// the thread's slot, for either kind of parallel work buffer.
template <class T>
std::unique_ptr<T> take_for_this_thread(runtime::BufferReserve<T>& reserve) {
  const int slot = runtime::WorkerPool::thread_slot();
  std::unique_ptr<T> buffer = reserve.take(slot);
  if (!buffer) buffer = std::make_unique<T>();
  buffer->home = slot;
  return buffer;
}

}  // namespace pinhole::processing::mc
