#include "measure/parallel_scheduler.hpp"

#include <algorithm>
#include <array>

namespace pinhole::processing::mc {

ParallelScheduler::ParallelScheduler(int threads, int depth, SlabStages& stages, std::vector<SlabRecord>& slabs,
                                     MeasureWorkerParts& workers)
    : threads_(threads),
      depth_(depth),
      stages_(stages),
      slabs_(slabs),
      workers_(workers),
      first_of_chunk_(std::make_unique<std::atomic<const PreparedSlice*>[]>(std::size_t(depth))),
      measured_early_(std::size_t(depth) + 1) {
  workers_.pool.grow_to(threads - 1);
  workers_.pool.wake_all();
}

// The pool may outlive the measurer (shared workers): its tasks finish while
// everything they read still exists (their exceptions no longer matter).
void ParallelScheduler::wait_all() {
  for (Task& task : in_flight_) {
    while (!task.done->ready() && workers_.pool.run_one()) {
    }
    task.done->wait();
  }
}

void ParallelScheduler::give_back(std::unique_ptr<SlabWork> w) {
  const std::size_t bytes = w->storage_bytes();
  const int home = w->home;  // (read before w is moved into the call)
  workers_.slabs.keep(home, std::move(w), bytes);
}

void ParallelScheduler::give_back_held() {
  for (std::unique_ptr<SlabWork>& w : measured_early_) {
    if (w) give_back(std::move(w));
  }
}

void ParallelScheduler::commit_finished() {
  while (!in_flight_.empty() && in_flight_.front().done->ready()) commit_oldest();
}

void ParallelScheduler::run_chunk(Chunk& c) const {
  for (auto& p : c.prepared) p = take_for_this_thread(workers_.prepared);
  for (auto& w : c.slabs) w = take_for_this_thread(workers_.slabs);
  if (c.count == 0) {
    stages_.measure(c.first, *c.lower, *c.upper, *c.slabs[0]);
    return;
  }
  // Each slab right after its upper slice, while both are in the cache.
  // The inner slices' masks are needed by their two slabs only, both in
  // this chunk: two masks of this thread's serve them all, staying in its
  // cache, instead of a mask of the chunk's own per slice; the end slices
  // keep theirs for the slabs between chunks.
  thread_local std::array<SliceMask, 2> scratch;
  for (int i = 0; i < c.count; ++i) {
    PreparedSlice& p = *c.prepared[std::size_t(i)];
    const bool end = i == 0 || i == c.count - 1;
    stages_.prepare(c.first + i, p, end ? p.in : scratch[std::size_t(i % 2)]);
    if (i == 0) first_of_chunk_[std::size_t(c.first)].store(&p, std::memory_order_release);
    if (i > 0) stages_.measure(c.first + i - 1, *c.prepared[std::size_t(i - 1)], p, *c.slabs[std::size_t(i - 1)]);
  }
  for (int i = 1; i + 1 < c.count; ++i) c.prepared[std::size_t(i)]->mask = nullptr;
  // The slab above this chunk, when the chunk there has prepared its first
  // slice already (it usually has: the two run at once), while this one's
  // last slice is still in this core's cache; otherwise a task of its own.
  const int last = c.first + c.count - 1;
  if (last + 1 < depth_) {
    if (const PreparedSlice* above = first_of_chunk_[std::size_t(last + 1)].load(std::memory_order_acquire)) {
      c.slab_above = take_for_this_thread(workers_.slabs);
      stages_.measure(last, *c.prepared.back(), *above, *c.slab_above);
    }
  }
}

void ParallelScheduler::commit_measured_early(int s) {
  if (s < 0 || s + 1 >= depth_) return;
  std::unique_ptr<SlabWork>& w = measured_early_[std::size_t(s + 1)];
  if (!w || !stages_.prepared_or_virtual(s) || !stages_.prepared_or_virtual(s + 1)) return;  // (its slices' labels first)
  stages_.commit_slab(s, *w);
  give_back(std::move(w));
}

void ParallelScheduler::form_chunks(bool all) {
  if (awaiting_.empty()) return;
  std::sort(awaiting_.begin(), awaiting_.end());
  std::size_t kept = 0;
  for (std::size_t i = 0; i < awaiting_.size();) {
    std::size_t j = i + 1;
    while (j < awaiting_.size() && awaiting_[j] == awaiting_[j - 1] + 1 && int(j - i) < kChunkSlices) ++j;
    if (all || int(j - i) == kChunkSlices) {
      submit_chunk(awaiting_[i], int(j - i));
    } else {
      for (std::size_t m = i; m < j; ++m) awaiting_[kept++] = awaiting_[m];
    }
    i = j;
  }
  awaiting_.resize(kept);
}

void ParallelScheduler::submit_chunk(int first, int count) {
  auto c = std::make_unique<Chunk>();
  c->first = first;
  c->count = count;
  c->prepared.resize(std::size_t(count));  // buffers taken by the thread that runs it
  for (int i = 0; i + 1 < count; ++i) {
    SlabRecord& slab = slabs_[first + i + 1];  // slab first + i
    slab.started = slab.submitted = true;
  }
  c->slabs.resize(std::size_t(std::max(count - 1, 0)));
  slices_in_flight_ += count;
  submit(std::move(c));
  limit_in_flight();
}

void ParallelScheduler::submit(std::unique_ptr<Chunk> c) {
  Chunk* target = c.get();
  std::shared_ptr<const runtime::TaskDone> done = workers_.pool.run([this, target] { run_chunk(*target); });
  in_flight_.push_back(Task{std::move(c), std::move(done)});
}

void ParallelScheduler::submit_slab_if_prepared(int s) {
  if (s < -1 || s > depth_ - 1) return;
  SlabRecord& slab = slabs_[s + 1];
  if (!slab.started || slab.submitted) return;
  const PreparedSlice* lower = stages_.prepared_or_virtual(s);
  const PreparedSlice* upper = stages_.prepared_or_virtual(s + 1);
  if (!lower || !upper) return;
  slab.submitted = true;
  auto c = std::make_unique<Chunk>();
  c->first = s;
  c->lower = lower;
  c->upper = upper;
  c->slabs.resize(1);
  submit(std::move(c));
}

void ParallelScheduler::limit_in_flight() {
  while (slices_in_flight_ > kSlicesInFlightPerThread * threads_) commit_oldest();
}

void ParallelScheduler::commit_oldest() {
  // Rather than wait, this thread runs queued tasks itself.
  while (!in_flight_.front().done->ready() && workers_.pool.run_one()) {
  }
  Task task = std::move(in_flight_.front());
  in_flight_.pop_front();
  task.done->get();  // waits; rethrows the task's exception, if it threw
  Chunk& c = *task.chunk;
  if (c.count == 0) {
    stages_.commit_slab(c.first, *c.slabs[0]);
    give_back(std::move(c.slabs[0]));
    return;
  }
  slices_in_flight_ -= c.count;
  for (int i = 0; i < c.count; ++i) stages_.commit_prepared(c.first + i, std::move(c.prepared[i]));
  for (int i = 0; i + 1 < c.count; ++i) {
    stages_.commit_slab(c.first + i, *c.slabs[i]);
    give_back(std::move(c.slabs[i]));
  }
  // The slabs at its ends (beyond the stack too: slab -1 and depth - 1):
  // measured early by the lower chunk's task, or tasks of their own now.
  const int last = c.first + c.count - 1;
  if (c.slab_above) {
    slabs_[last + 1].submitted = true;
    measured_early_[std::size_t(last + 1)] = std::move(c.slab_above);
  }
  commit_measured_early(c.first - 1);
  commit_measured_early(last);
  submit_slab_if_prepared(c.first - 1);
  submit_slab_if_prepared(last);
}

void ParallelScheduler::drain() {
  form_chunks(true);
  while (!in_flight_.empty()) commit_oldest();
}

}  // namespace pinhole::processing::mc
