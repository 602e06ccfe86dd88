#pragma once

// How the process's heap treats freed memory: a process-wide choice, so the
// programs make it at start-up (pinhole, pinholed, the benchmarks), never the
// library behind their back.
//
// glibc hands the free top of a heap back to the kernel once it exceeds a
// trim threshold that it adjusts as it goes, and serves blocks above a
// (likewise moving) mmap threshold with a fresh mapping each time. Either way
// the next measurer's slice buffers arrive as untouched pages and every page
// costs a fault to zero: in the measurer's parallel mode, whose worker
// threads allocate from arenas that are trimmed on each large free, that
// happens to every measurer's buffers (the parallel mode in
// docs/performance.md). Fixed thresholds keep up to kTrimThresholdBytes of freed
// memory per arena for the next scan, and keep slices up to
// kMmapThresholdBytes (a 2048 x 2048 float slice) on the heap.

#include <cstddef>

namespace pinhole::processing {

inline constexpr std::size_t kTrimThresholdBytes = std::size_t(64) << 20;
inline constexpr std::size_t kMmapThresholdBytes = std::size_t(16) << 20;

// Sets both thresholds unless MALLOC_TRIM_THRESHOLD_ or MALLOC_MMAP_THRESHOLD_
// is in the environment (which then wins, as glibc documents). A no-op
// without glibc. Call before starting threads.
void keep_freed_heap_for_reuse();

}  // namespace pinhole::processing
