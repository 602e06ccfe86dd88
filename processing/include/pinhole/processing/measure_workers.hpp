#pragma once
// The threads and reusable work buffers of the measurer's parallel mode
// (MeasureSettings::threads > 1). A measurer given none makes its own and
// lets them go with it. A program that measures one stack after another
// passes the same workers to each measurer: then no measurer starts threads
// (70-500 us each on a VM) or touches fresh pages for its buffers, and the
// workers' caches stay warm. Measurers may share workers while they run, on
// any threads: no task ever waits for another.

#include <memory>

namespace pinhole::processing {

namespace mc {
struct MeasureWorkerParts;
}

class MeasureWorkers {
 public:
  MeasureWorkers();
  ~MeasureWorkers();
  MeasureWorkers(const MeasureWorkers&) = delete;
  MeasureWorkers& operator=(const MeasureWorkers&) = delete;

  // The pool and reserves themselves (measure/measure_worker_parts.hpp).
  mc::MeasureWorkerParts& parts() const { return *parts_; }

 private:
  std::unique_ptr<mc::MeasureWorkerParts> parts_;
};

}  // namespace pinhole::processing
