#include "pinhole/processing/object_measurement.hpp"

namespace pinhole::processing {

std::ostream& operator<<(std::ostream& os, const ObjectMeasurement& o) {
  os << "Object{id " << o.id << ", volume " << o.volume_um3 << " um3, enclosed "
     << o.enclosed_volume_um3 << " um3, area " << o.area_um2 << " um2, centroid ("
     << o.centroid_um[0] << ", " << o.centroid_um[1] << ", " << o.centroid_um[2] << ") um, voxels "
     << o.voxels << ", sphericity " << o.sphericity;
  if (o.touches_border) os << ", touches border";
  if (o.below_resolution) os << ", below resolution";
  return os << (o.closed ? ", closed" : ", open") << "}";
}

std::ostream& operator<<(std::ostream& os, const MeasurementResult& r) {
  os << "MeasurementResult{" << (r.final ? "final" : "live") << ", iso " << r.iso
     << (r.iso_resolved ? "" : " (unresolved)") << ", slices " << r.slices_received << ", slabs "
     << r.slabs_measured << "/" << r.slabs_total << ", " << r.objects.size() << " objects, "
     << r.small_objects << " small";
  for (const auto& w : r.warnings) os << ", warning: " << w;
  os << "}";
  for (const auto& o : r.objects) os << "\n  " << o;
  return os;
}

}  // namespace pinhole::processing
