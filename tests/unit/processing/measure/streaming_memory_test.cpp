// The streaming bound: with a numeric iso and slices in order, the heap the
// measurer holds does not grow with the number of slices. Counted by this
// binary's own operator new/delete (live bytes, peak).

#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "pinhole/processing/streaming_measurer.hpp"

namespace {
std::atomic<long long> live_bytes{0}, peak_bytes{0};

void* counted_alloc(std::size_t n) {
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  const long long now = live_bytes += static_cast<long long>(malloc_usable_size(p));
  long long peak = peak_bytes.load();
  while (now > peak && !peak_bytes.compare_exchange_weak(peak, now)) {
  }
  return p;
}
void counted_free(void* p) {
  if (!p) return;
  live_bytes -= static_cast<long long>(malloc_usable_size(p));
  std::free(p);
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, std::size_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_free(p); }

namespace pinhole::processing {
namespace {

// A bright column through the whole stack: one object open from first slice to last.
// auto_iso: iso auto; spill: slices that wait (for the level, or for a
// neighbour) in a spill store; dual_pass: the even slices, then the odd ones.
long long peak_while_measuring(int depth, Prefilter prefilter, bool spill = false, bool auto_iso = false,
                               bool dual_pass = false) {
  constexpr int kW = 96, kH = 80;
  std::vector<std::uint8_t> slice(kW * kH, 10);
  for (int y = 30; y < 50; ++y) {
    for (int x = 40; x < 60; ++x) slice[y * kW + x] = 250;
  }
  MeasureSettings s;
  if (!auto_iso) s.iso = 130;
  if (dual_pass) s.auto_iso_stride = 2;  // the level from pass 1, as a dual-pass scan has it
  s.prefilter = prefilter;
  StreamingMeasurer m(Grid{kW, kH, depth, 0.2, 0.2}, s, spill ? make_spill_store(::testing::TempDir()) : nullptr);
  const long long before = live_bytes.load();
  peak_bytes = before;
  std::vector<int> order;
  for (int k = 0; k < depth; k += dual_pass ? 2 : 1) order.push_back(k);
  for (int k = 1; dual_pass && k < depth; k += 2) order.push_back(k);
  for (int k : order) m.push(k, 0.25 * k, SliceView{kW, kH, 8, slice.data(), 0});
  EXPECT_EQ(m.result().objects.size(), 1u);
  return peak_bytes.load() - before;
}

TEST(StreamingMemory, HeldMemoryDoesNotGrowWithTheNumberOfSlices) {
  for (Prefilter prefilter : {Prefilter::None, Prefilter::Median3D, Prefilter::Gaussian3D}) {
    const long long short_stack = peak_while_measuring(40, prefilter);
    const long long long_stack = peak_while_measuring(400, prefilter);
    SCOPED_TRACE(std::string(to_string(prefilter)));
    // What may grow is per-object state kept per slab, so that the sums run in
    // slab order whatever the arrival order: a few hundred bytes a slab (with
    // the blur correction, on with gaussian-3d, once the slab's curvature
    // tiles are folded into one patch per object/background pair). A slice
    // left behind would be 7.7 KB (8-bit) or 31 KB (float) a slice on top.
    const long long per_slab_allowance = 2000;
    EXPECT_LT(long_stack - short_stack, 360 * per_slab_allowance) << short_stack << " -> " << long_stack;
  }
}

// iso auto in a single pass: the level needs the last slice, so every slice
// waits for it - in the store, not in memory.
TEST(StreamingMemory, SlicesHeldForTheAutoIsoInAStoreDoNotGrowMemory) {
  for (Prefilter prefilter : {Prefilter::None, Prefilter::Median2D, Prefilter::Gaussian3D}) {
    SCOPED_TRACE(std::string(to_string(prefilter)));
    const long long short_stack = peak_while_measuring(40, prefilter, true, true);
    const long long long_stack = peak_while_measuring(400, prefilter, true, true);
    EXPECT_LT(long_stack - short_stack, 360 * 2000) << short_stack << " -> " << long_stack;
    // Without the store, the 360 slices more wait in memory (7.7 KB each).
    const long long held = peak_while_measuring(400, prefilter, false, true) -
                           peak_while_measuring(40, prefilter, false, true);
    EXPECT_GT(held, 360 * 7680) << "the measurement above would not see slices held in memory";
  }
}

// A dual pass: pass 1 waits for its neighbours from pass 2 - in the store,
// not in memory, for a numeric level and for an auto one from pass 1.
TEST(StreamingMemory, Pass1OfADualPassInAStoreDoesNotGrowMemory) {
  for (Prefilter prefilter : {Prefilter::None, Prefilter::Gaussian3D}) {
    for (bool auto_iso : {false, true}) {
      SCOPED_TRACE(std::string(to_string(prefilter)) + (auto_iso ? ", auto iso" : ", fixed iso"));
      const long long short_stack = peak_while_measuring(40, prefilter, true, auto_iso, true);
      const long long long_stack = peak_while_measuring(400, prefilter, true, auto_iso, true);
      EXPECT_LT(long_stack - short_stack, 360 * 2000) << short_stack << " -> " << long_stack;
      // Without the store, the 180 pass-1 slices more wait in memory.
      const long long held = peak_while_measuring(400, prefilter, false, auto_iso, true) -
                             peak_while_measuring(40, prefilter, false, auto_iso, true);
      EXPECT_GT(held, 180 * 7680) << "the measurement above would not see slices held in memory";
    }
  }
}

}  // namespace
}  // namespace pinhole::processing
