#include "pinhole/processing/heap_policy.hpp"

#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace pinhole::processing {

void keep_freed_heap_for_reuse() {
#if defined(__GLIBC__)
  if (std::getenv("MALLOC_TRIM_THRESHOLD_") || std::getenv("MALLOC_MMAP_THRESHOLD_")) return;
  mallopt(M_MMAP_THRESHOLD, int(kMmapThresholdBytes));
  mallopt(M_TRIM_THRESHOLD, int(kTrimThresholdBytes));
#endif
}

}  // namespace pinhole::processing
