#pragma once

#include <vector>

#include "dividing/sums_forest.hpp"
#include "pinhole/processing/object_measurement.hpp"

namespace pinhole::processing::dividing {

// The objects of `objects` as ObjectMeasurements, numbered 1.. in the scan
// order of their first piece (z, then y, then x). Those below min_object_um3
// are counted in small_objects instead. open: objects still growing (any
// member id); the others are closed.
void list_objects(SumsForest& objects, const std::vector<int>& open, double min_object_um3,
                  double iso, MeasurementResult& result);

}  // namespace pinhole::processing::dividing
