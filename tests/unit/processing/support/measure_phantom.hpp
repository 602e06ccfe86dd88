#pragma once

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "pinhole/processing/streaming_measurer.hpp"
#include "support/phantom.hpp"

namespace pinhole::processing::testing {

inline SliceView view_of(const Phantom& ph, int k) {
  SliceView v;
  v.width = ph.grid.width;
  v.height = ph.grid.height;
  if (!ph.slices8.empty()) {
    v.bits = 8;
    v.data = ph.slices8[k].data();
  } else {
    v.bits = 16;
    v.data = ph.slices16[k].data();
  }
  return v;
}

inline std::vector<int> in_order(int depth) {
  std::vector<int> o(depth);
  std::iota(o.begin(), o.end(), 0);
  return o;
}

inline MeasurementResult measure(const Phantom& ph, const MeasureSettings& settings,
                                 const std::vector<int>& order) {
  StreamingMeasurer m(ph.grid, settings);
  for (int k : order) m.push(k, ph.z_um[k], view_of(ph, k));
  return m.result();
}

inline MeasurementResult measure(const Phantom& ph, const MeasureSettings& settings) {
  return measure(ph, settings, in_order(ph.grid.depth));
}

}  // namespace pinhole::processing::testing
