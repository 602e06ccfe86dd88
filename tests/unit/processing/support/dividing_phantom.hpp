#pragma once

// Phantoms (support/phantom.hpp) through the dividing-cubes measurer, and as
// plain samples for support/dividing_reference.hpp.

#include <cstdint>
#include <vector>

#include "pinhole/processing/dividing_cubes.hpp"
#include "support/measure_phantom.hpp"

namespace pinhole::processing::testing {

inline MeasurementResult measure_dividing(const Phantom& ph,
                                          const DividingCubesSettings& settings) {
  DividingCubesMeasurer m(ph.grid, settings);
  for (int k = 0; k < ph.grid.depth; ++k) m.push(k, ph.z_um[k], view_of(ph, k));
  return m.result();
}

inline std::vector<std::vector<std::uint16_t>> samples_of(const Phantom& ph) {
  std::vector<std::vector<std::uint16_t>> out;
  for (int k = 0; k < ph.grid.depth; ++k) {
    if (!ph.slices8.empty()) {
      out.emplace_back(ph.slices8[k].begin(), ph.slices8[k].end());
    } else {
      out.push_back(ph.slices16[k]);
    }
  }
  return out;
}

}  // namespace pinhole::processing::testing
