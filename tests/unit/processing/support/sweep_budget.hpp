#pragma once

// How much of an accuracy sweep to run. The plain suite runs every case and
// checks the bounds; the sanitizer suite (make test-asan sets
// PINHOLE_SWEEP_QUICK=1) runs the first cases of every row, which takes each
// row's code path under ASan and UBSan in a fraction of the time, and leaves
// the bounds, which need every case, to the plain run.

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace pinhole::processing::testing {

inline bool quick_sweep() { return std::getenv("PINHOLE_SWEEP_QUICK") != nullptr; }

// The number of cases to run of `full`: all, or `quick` of them.
inline int sweep_cases(int full, int quick = 2) { return quick_sweep() ? std::min(full, quick) : full; }

// True when the bounds are to be checked; otherwise says so once per row.
inline bool check_sweep_bounds() {
  if (!quick_sweep()) return true;
  std::printf("quick sweep (PINHOLE_SWEEP_QUICK): first cases only, bounds not checked\n");
  return false;
}

}  // namespace pinhole::processing::testing
