#pragma once

// The measurer's 3-D prefilter, when it has one (gaussian-3d or median-3d),
// and the clip restoration that goes with gaussian-3d under an auto iso:
// voxels at the top of the range (the clip level) read as restored_clipped()
// gives them (their mean given the neighbours', IsoEstimate::clipped_mean_near),
// added to the smoothed slices as sparse deltas
// (SliceSmoother::add_blurred_deltas()). Every path (the level's step pass,
// the measurement, live or not) adds them this one way, after the
// smoothing: the same bits.

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "filters/slice_smoother.hpp"
#include "filters/stack_filter.hpp"
#include "measure/slice_record.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::processing::mc {

class Prefilter3D {
 public:
  Prefilter3D(const Grid& grid, const MeasureSettings& settings);

  bool active() const { return filter_ != nullptr; }
  filters::StackFilter& filter() { return *filter_; }
  const filters::StackFilter& filter() const { return *filter_; }
  filters::SliceSmoother* gaussian() const { return gaussian_; }
  // A fresh gaussian-3d smoother in place of the one that ran (live smoothing abandoned).
  void restart_gaussian();

  // The restoration is on once the level's estimate is known and valid.
  void restore_clipped_above(const IsoEstimate* estimate, int bits) {
    estimate_ = estimate;
    clip_level_ = bits == 8 ? 255.0f : 65535.0f;
  }
  bool restores_clipped() const { return gaussian_ && estimate_ && std::isfinite(clip_level_); }
  const IsoEstimate& estimate() const { return *estimate_; }
  // The restored values of clipped samples as what they add to the samples.
  filters::SliceSmoother::Deltas clip_deltas(const std::vector<std::pair<std::uint32_t, float>>& restored) const;
  // The restoration of a slice's samples, as deltas.
  filters::SliceSmoother::Deltas clip_deltas(int bits, const void* samples, int width, int height) const {
    return clip_deltas(restored_clipped(*estimate_, bits, samples, width, height));
  }
  // Slice k of smoother sm, as taken: its window's restoration added.
  void add_clip_deltas(filters::SliceSmoother& sm, int k,
                       const std::function<const filters::SliceSmoother::Deltas*(int)>& deltas,
                       std::vector<float>& smoothed) const {
    if (restores_clipped()) sm.add_blurred_deltas(k, deltas, smoothed.data());
  }
  // The same for the measurer's own smoother, from the slices' deltas.
  void add_clip_deltas(int k, const SliceTable& slices, std::vector<float>& smoothed) const;
  // The rows slice k's restoration adds to (none without one).
  void rows_restored(int k, const SliceTable& slices, std::vector<std::uint8_t>& rows) const;

 private:
  const Grid grid_;
  const MeasureSettings& settings_;
  std::unique_ptr<filters::StackFilter> filter_;
  filters::SliceSmoother* gaussian_ = nullptr;  // filter_, when it is gaussian-3d
  const IsoEstimate* estimate_ = nullptr;
  float clip_level_ = std::numeric_limits<float>::infinity();
};

}  // namespace pinhole::processing::mc
