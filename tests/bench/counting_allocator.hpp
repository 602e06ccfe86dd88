#pragma once
// Heap accounting for the memory benchmark: counting_allocator.cpp replaces the
// global operator new/delete of the binary it is linked into, so every C++
// allocation (std::vector, std::map, make_unique, ...) is counted exactly, by
// its usable size, rather than guessed from the resident set.

#include <cstddef>

namespace pinhole::bench::heap {

std::size_t live_bytes();   // allocated and not yet freed, now
std::size_t peak_bytes();   // the highest live_bytes() since the last reset_peak()
void reset_peak();          // peak := live now
std::size_t allocations();  // operator new calls since the start

}  // namespace pinhole::bench::heap
