#include "pinhole/processing/measure_workers.hpp"

#include "measure/measure_worker_parts.hpp"

namespace pinhole::processing {

MeasureWorkers::MeasureWorkers() : parts_(std::make_unique<mc::MeasureWorkerParts>()) {}
MeasureWorkers::~MeasureWorkers() = default;

}  // namespace pinhole::processing
