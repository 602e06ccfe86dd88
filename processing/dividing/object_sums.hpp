#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

namespace pinhole::processing::dividing {

// What is known of one object (or one piece of it), in um.
struct ObjectSums {
  double volume = 0, area = 0;
  std::array<double, 3> moment{};  // sum of position times volume
  std::array<double, 3> lo{kFar, kFar, kFar}, hi{-kFar, -kFar, -kFar};
  std::uint64_t voxels = 0;
  bool border = false;

  static constexpr double kFar = std::numeric_limits<double>::infinity();

  void extend(const std::array<double, 3>& box_lo, const std::array<double, 3>& box_hi) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], box_lo[i]);
      hi[i] = std::max(hi[i], box_hi[i]);
    }
  }
  void add(const ObjectSums& o) {
    volume += o.volume;
    area += o.area;
    for (int i = 0; i < 3; ++i) moment[i] += o.moment[i];
    extend(o.lo, o.hi);
    voxels += o.voxels;
    border |= o.border;
  }
};

}  // namespace pinhole::processing::dividing
