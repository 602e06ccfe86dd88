#pragma once

#include <functional>
#include <memory>

#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/measure_settings.hpp"
#include "pinhole/processing/measure_workers.hpp"
#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/slice.hpp"
#include "pinhole/processing/slice_store.hpp"
#include "pinhole/processing/surface_mesh.hpp"

namespace pinhole::processing {

// Measures every object of a z-stack while its slices arrive.
//
// A slab (two z-adjacent slices of the final grid) is polygonised as soon as
// both of its slices are present, whatever the arrival order; a slice's pixels
// are released once both slabs that use it are done. The stack is padded with
// background all round so every surface closes. Results are bit-identical for
// every arrival order. See docs/measurement.md for the method.
class StreamingMeasurer {
 public:
  // Throws std::invalid_argument on an unusable grid or settings (depth < 2,
  // non-positive pixel size, non-finite iso, ...). store: where slices that
  // wait go (slice_store.hpp: for an auto iso, or for a neighbour); without
  // one, they wait in memory. The numbers are the same bits either way.
  // workers: the parallel mode's threads and buffers (measure_workers.hpp),
  // to share with other measurers; without them it makes its own.
  StreamingMeasurer(Grid grid, MeasureSettings settings, std::unique_ptr<SliceStore> store = nullptr,
                    std::shared_ptr<MeasureWorkers> workers = nullptr);
  ~StreamingMeasurer();
  StreamingMeasurer(StreamingMeasurer&&) noexcept;
  StreamingMeasurer& operator=(StreamingMeasurer&&) noexcept;

  // grid_index in [0, depth); z_um = the exact z of that slice (stage
  // read-back), possibly non-uniform. Copies what it needs. Throws
  // std::invalid_argument on wrong size, bits mismatch, duplicate index, index
  // out of range, non-finite z, or z not strictly increasing with grid index;
  // std::runtime_error when the store fails (the measurer is then unusable).
  void push(int grid_index, double z_um, const SliceView& slice);
  // The same without the copy: keeps keep_alive, which owns slice.data, for
  // as long as it reads the pixels, which must not change meanwhile. (It
  // copies after all when the rows are not tightly packed or the prefilter is
  // the 2-D median, whose output it keeps instead.)
  void push(int grid_index, double z_um, const SliceView& slice, std::shared_ptr<const void> keep_alive);

  bool complete() const;
  // Live: what is measured so far, work in flight (threads > 1) finished first.
  MeasurementResult snapshot();
  // What is measured so far, as committed: changes nothing, whoever calls it
  // and however often (with threads > 1 it may lag a chunk behind snapshot()).
  MeasurementResult measured_so_far() const;
  // Called on the pushing thread whenever a push has measured further slabs,
  // with the count of slabs measured: live results at slab granularity.
  void on_slabs_measured(std::function<void(int slabs_measured)> listener);
  MeasurementResult result() const;    // final; throws std::logic_error if !complete()
  // The surface result() integrated, triangles tagged with result()'s object
  // ids. The same bits for every arrival order. Throws std::logic_error unless
  // complete() and MeasureSettings::keep_mesh.
  SurfaceMesh mesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pinhole::processing
