#include "segmentation/ellipse_fit_measurement.hpp"

#include <algorithm>
#include <limits>

#include "pinhole/processing/streaming_measurer.hpp"

namespace pinhole::processing::segmentation {

namespace {

double marching_cubes_area(const CumulativeSpace& space) {
  MeasureSettings settings;
  settings.iso = 127.5;
  settings.prefilter = Prefilter::None;
  const Grid grid{space.size[0], space.size[1], space.size[2], space.cell_um(0), space.cell_um(1)};
  StreamingMeasurer measurer(grid, settings);
  const std::size_t plane = std::size_t(space.size[0]) * space.size[1];
  for (int k = 0; k < space.size[2]; ++k) {
    const SliceView slice{space.size[0], space.size[1], 8, space.value.data() + k * plane, 0};
    measurer.push(k, space.centre_um(2, k), slice);
  }
  double area = 0;
  for (const ObjectMeasurement& o : measurer.result().objects) area += o.area_um2;
  return area;
}

}  // namespace

SpaceMeasurement measure_space(const CumulativeSpace& space) {
  SpaceMeasurement m;
  std::array<double, 3> sum{};
  std::array<int, 3> lo{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
                        std::numeric_limits<int>::max()};
  std::array<int, 3> hi{-1, -1, -1};
  std::size_t at = 0;
  for (int k = 0; k < space.size[2]; ++k) {
    for (int j = 0; j < space.size[1]; ++j) {
      for (int i = 0; i < space.size[0]; ++i, ++at) {
        if (space.value[at] < kCumulativeInside) continue;
        ++m.cells;
        const int index[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          sum[std::size_t(a)] += space.centre_um(a, index[a]);
          lo[std::size_t(a)] = std::min(lo[std::size_t(a)], index[a]);
          hi[std::size_t(a)] = std::max(hi[std::size_t(a)], index[a]);
        }
      }
    }
  }
  if (m.cells == 0) return m;
  const double cell_volume = space.cell_um(0) * space.cell_um(1) * space.cell_um(2);
  m.volume_um3 = double(m.cells) * cell_volume;
  for (int a = 0; a < 3; ++a) {
    const std::size_t s = std::size_t(a);
    m.centroid_um[s] = sum[s] / double(m.cells);
    m.bbox_min_um[s] = space.centre_um(a, lo[s]) - 0.5 * space.cell_um(a);
    m.bbox_max_um[s] = space.centre_um(a, hi[s]) + 0.5 * space.cell_um(a);
  }
  m.area_um2 = marching_cubes_area(space);
  return m;
}

}  // namespace pinhole::processing::segmentation
