#pragma once

#include <algorithm>
#include <cstdint>

namespace pinhole::processing::dividing {

// The inside cells of one line of a voxel cube's smallest cubes along x:
// [begin, end) in cell units. The trilinear interpolant is linear along an
// axis-parallel line, so its inside cells there always form one run (a prefix,
// a suffix, the whole line or nothing). Empty: begin == end == 0.
struct LineRun {
  std::uint8_t begin = 0, end = 0;

  int length() const { return end - begin; }
  bool empty() const { return end == 0; }
  bool holds(int u) const { return u >= begin && u < end; }
};

inline int overlap(LineRun a, LineRun b) {
  const int lo = std::max(a.begin, b.begin), hi = std::min(a.end, b.end);
  return hi > lo ? hi - lo : 0;
}

}  // namespace pinhole::processing::dividing
