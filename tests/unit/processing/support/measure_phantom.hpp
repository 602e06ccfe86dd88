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

// A 3 um ball (radius) through a confocal PSF (the sweep's) at 25 photons in its
// interior: where raw marching cubes inflates the area and filters compete.
inline Phantom photon_limited_ball() {
  PhantomSpec spec;
  spec.width = spec.height = 48;
  spec.depth = 34;
  spec.psf_sigma_xy_um = 0.106;
  spec.psf_sigma_z_um = 0.297;
  spec.photons_at_plateau = 25;
  Ellipsoid e;
  e.center_um = {4.6, 4.6, 4.4};
  e.semi_axes_um = {3, 3, 3};
  return render(spec, {e});
}

inline MeasurementResult measure(const Phantom& ph, const MeasureSettings& settings) {
  return measure(ph, settings, in_order(ph.grid.depth));
}

}  // namespace pinhole::processing::testing
