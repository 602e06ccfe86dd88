#pragma once

// Scheduling with MeasureSettings::threads > 1: stages B and C run as tasks
// on a worker pool (threads - 1 of its own, plus the caller whenever it would
// wait), their results committed on the caller's thread in the order they
// were started. A task is a chunk: a run of consecutive slices, present and
// final, that it prepares, with the slabs between them. Its slices stay in
// one core's cache, and it is long enough (about half a millisecond at
// 512 x 512) that queueing it costs nothing next to it. A slab between two
// chunks is measured by the lower chunk's task when the upper chunk has
// prepared its first slice by then; otherwise it (and a slab beyond the
// stack) is a task of its own once both its slices' chunks are committed, so
// no task ever waits for another. Every result is a function of its inputs
// alone and every commit is order-independent (as for any arrival order), so
// the bits are the same however the slices were grouped and whoever measured
// a slab.

#include <atomic>
#include <cstddef>
#include <deque>
#include <memory>
#include <vector>

#include "measure/measure_worker_parts.hpp"
#include "measure/slab_measurement.hpp"
#include "measure/slab_record.hpp"
#include "measure/slice_preparation.hpp"
#include "runtime/worker_pool.hpp"

namespace pinhole::processing::mc {

// The stages the scheduler runs (const: on any thread) and commits (on the
// caller's thread), as the measurer defines them.
class SlabStages {
 public:
  virtual void prepare(int k, PreparedSlice& p, SliceMask& mask) const = 0;
  virtual void measure(int s, const PreparedSlice& lower, const PreparedSlice& upper, SlabWork& w) const = 0;
  virtual void commit_prepared(int k, std::unique_ptr<PreparedSlice> p) = 0;
  virtual void commit_slab(int s, SlabWork& w) = 0;
  // Slice k's preparation once committed (null before), or the virtual slices'.
  virtual const PreparedSlice* prepared_or_virtual(int k) = 0;

 protected:
  ~SlabStages() = default;
};

class ParallelScheduler {
 public:
  static constexpr int kChunkSlices = 8;
  // Slices held by tasks in flight, per thread, before a push waits: one
  // chunk's worth. Every slice in flight has buffers of its own, written by
  // whichever thread runs it; more would spread them over more memory than
  // the caches hold.
  static constexpr int kSlicesInFlightPerThread = kChunkSlices;

  // The workers' pool gets threads - 1 threads of its own; it is woken now,
  // so that they are spinning, not asleep, when the first chunk comes a few
  // pushes later.
  ParallelScheduler(int threads, int depth, SlabStages& stages, std::vector<SlabRecord>& slabs,
                    MeasureWorkerParts& workers);
  ParallelScheduler(const ParallelScheduler&) = delete;
  ParallelScheduler& operator=(const ParallelScheduler&) = delete;
  ~ParallelScheduler() { wait_all(); }
  // Waits for the tasks in flight (they read the measurer's slices), without
  // committing them: the measurer is going away.
  void wait_all();

  // Slice k is present and final: it joins the slices awaiting a chunk.
  void slice_usable(int k) { awaiting_.push_back(k); }
  // Queues the full chunks among the awaiting slices: runs of kChunkSlices
  // consecutive ones, or, when `all`, every run however short (the stack is
  // complete, a snapshot is asked for, or the pool is idle and a short chunk
  // now beats a full one later).
  void form_chunks(bool all);
  // Slab s can be measured: a task of its own once both its slices are
  // prepared (committed), unless a chunk measures or measured it.
  void submit_slab_if_prepared(int s);
  bool idle() const { return in_flight_.empty(); }
  // The tasks that are done, committed in start order.
  void commit_finished();
  // Every awaiting slice chunked, and every task done and committed.
  void drain();
  // The slab results a task measured early, given back to the workers.
  void give_back_held();

  int threads() const { return threads_; }
  // Spare buffers a measurer keeps: slices in flight are released later than
  // one thread's, and each buffer made anew costs its page faults again.
  std::size_t spare_buffers(std::size_t one_thread) const {
    return one_thread + std::size_t(kSlicesInFlightPerThread * threads_);
  }

 private:
  struct Chunk {
    int first = 0, count = 0;  // slices [first, first + count), or one slab `first` when count = 0
    std::vector<std::unique_ptr<PreparedSlice>> prepared;
    std::vector<std::unique_ptr<SlabWork>> slabs;  // slab first + i, i < count - 1 (or the one slab)
    const PreparedSlice *lower = nullptr, *upper = nullptr;  // the one slab's slices
    std::unique_ptr<SlabWork> slab_above;  // slab first + count - 1, when its task measured it
  };
  struct Task {
    std::unique_ptr<Chunk> chunk;
    std::shared_ptr<const runtime::TaskDone> done;
  };

  void run_chunk(Chunk& c) const;
  void submit_chunk(int first, int count);
  void submit(std::unique_ptr<Chunk> c);
  void limit_in_flight();
  void commit_oldest();
  void commit_measured_early(int s);
  void give_back(std::unique_ptr<SlabWork> w);

  int threads_;
  int depth_;
  SlabStages& stages_;
  std::vector<SlabRecord>& slabs_;
  MeasureWorkerParts& workers_;
  std::deque<Task> in_flight_;  // started on the pool, in start order
  std::vector<int> awaiting_;   // slices present and final, in no chunk yet
  int slices_in_flight_ = 0;
  // Slice k's preparation, published by the task of the chunk it begins once
  // done (the chunk below reads it for the slab between them).
  std::unique_ptr<std::atomic<const PreparedSlice*>[]> first_of_chunk_;
  // Slabs between two chunks that the lower chunk's task measured, held from
  // its commit until the upper chunk's (by slab s at s + 1).
  std::vector<std::unique_ptr<SlabWork>> measured_early_;
};

}  // namespace pinhole::processing::mc
