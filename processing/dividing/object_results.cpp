#include "dividing/object_results.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pinhole::processing::dividing {

void list_objects(SumsForest& objects, const std::vector<int>& open, double min_object_um3,
                  double iso, MeasurementResult& result) {
  const std::vector<ObjectSums> totals = objects.totals();
  std::vector<char> is_open(totals.size(), 0);
  for (int o : open) is_open[std::size_t(objects.find(o))] = 1;
  std::vector<int> roots;
  for (int x = 0; x < objects.size(); ++x) {
    if (objects.is_root(x)) roots.push_back(x);
  }
  std::sort(roots.begin(), roots.end(),
            [&](int a, int b) { return objects.root_key(a) < objects.root_key(b); });
  for (int r : roots) {
    const ObjectSums& s = totals[std::size_t(r)];
    ObjectMeasurement m;
    m.volume_um3 = s.volume;
    m.enclosed_volume_um3 = s.volume;  // cavities are not told apart
    m.area_um2 = s.area;
    for (int i = 0; i < 3; ++i) {
      m.centroid_um[i] = s.volume > 0 ? s.moment[i] / s.volume : 0.0;
      m.bbox_min_um[i] = s.lo[i];
      m.bbox_max_um[i] = s.hi[i];
    }
    m.voxels = s.voxels;
    m.sphericity = s.area > 0 && s.volume > 0
                       ? std::cbrt(std::numbers::pi) * std::pow(6.0 * s.volume, 2.0 / 3.0) / s.area
                       : 0.0;
    m.touches_border = s.border;
    m.closed = !is_open[std::size_t(r)];
    m.iso = iso;
    if (m.volume_um3 < min_object_um3) {
      ++result.small_objects;
      continue;
    }
    m.id = int(result.objects.size()) + 1;
    result.objects.push_back(m);
  }
}

}  // namespace pinhole::processing::dividing
