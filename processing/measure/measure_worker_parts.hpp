#pragma once
// What MeasureWorkers holds: the pool that runs the parallel mode's tasks and
// the reserves of the buffers those tasks write, kept for the pool's threads
// (runtime/buffer_reserve.hpp).

#include <cstddef>

#include "measure/slab_measurement.hpp"
#include "measure/slice_preparation.hpp"
#include "runtime/buffer_reserve.hpp"
#include "runtime/worker_pool.hpp"

namespace pinhole::processing::mc {

constexpr std::size_t kReserveBytesPerSlot = std::size_t(8) << 20;  // of each kind

struct MeasureWorkerParts {
  runtime::BufferReserve<PreparedSlice> prepared{kReserveBytesPerSlot};
  runtime::BufferReserve<SlabWork> slabs{kReserveBytesPerSlot};
  runtime::WorkerPool pool;  // (last: its threads are joined before the reserves go)
};

}  // namespace pinhole::processing::mc
