#pragma once
// What a scan's measurement of one channel shows while the scan runs: every
// object measured so far, at the final level once it is known and before that
// at a provisional one estimated from the slices seen so far.

#include <string>
#include <vector>

#include "pinhole/processing/object_measurement.hpp"

namespace pinhole::acquisition {

struct LiveMeasurement {
  std::string channel;
  // The level is estimated from the slices seen so far (an auto iso that has
  // not resolved yet): the numbers will change, and the final ones do not
  // depend on them.
  bool provisional = false;
  double iso = 0;
  int slices_seen = 0;     // of the slices the level comes from (pass 1 of several)
  int slices_planned = 0;  // of those
  int slabs_measured = 0, slabs_total = 0;
  std::vector<processing::ObjectMeasurement> objects;
};

// How often live numbers go out, and what the provisional measurement may cost.
struct LiveOptions {
  // At most one LiveMeasurement per channel this often (wall time; at least 10 ms).
  double interval_s = 0.25;
  // CPU time the provisional measurement may take, as a fraction of the
  // scan's wall time so far, on a thread that runs only when a core is idle.
  double cpu_fraction = 0.5;
  // Whether that thread runs at idle priority (SCHED_IDLE), as it should
  // beside a scan; tests that need its numbers at any load turn it off.
  bool idle_priority = true;
  // Frames held for it beyond this many bytes stop it (its last numbers stay).
  std::uint64_t held_bytes_limit = std::uint64_t(256) << 20;
};

}  // namespace pinhole::acquisition
