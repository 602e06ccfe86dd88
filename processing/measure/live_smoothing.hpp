#pragma once

// Live smoothing: a single pass (slices in z order) with gaussian-3d, an auto
// iso from every slice and a store that gives another
// (SliceStore::another()). Each slice is smoothed as soon as its window is
// complete, without the clip restoration (which needs the level), and waits
// in a store of its own as floats; its clipped voxels are noted. Once the
// level is known only the restoration's sparse deltas, the step pass and the
// measurement are left after the last frame, instead of two smoothings of
// the whole stack. The smoother's window is all it holds of the slices. A
// slice out of z order, or more clipped voxels than kClippedBudget, ends it
// (abandon()): the slices then wait unsmoothed, as without it. Either way
// the same bits: the restoration is added after the smoothing on every path.

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "measure/prefilter_3d.hpp"
#include "measure/slice_intake.hpp"
#include "measure/slice_record.hpp"
#include "pinhole/processing/estimate_iso.hpp"
#include "pinhole/processing/slice_store.hpp"
#include "threshold/step_contrast.hpp"

namespace pinhole::processing::mc {

class LiveSmoothing {
 public:
  static constexpr std::size_t kClippedBudget = std::size_t(1) << 20;  // about 24 MB of notes

  // On when wanted (gaussian-3d, an auto iso from every slice) and the
  // intake's store gives two more stores; otherwise off for good.
  LiveSmoothing(SliceTable& slices, SliceIntake& intake, Prefilter3D& prefilter, bool wanted);

  bool on() const { return on_; }
  // The grid index it takes next: a slice pushed out of z order ends it.
  int next() const { return next_; }
  // Slice k, the next in z order: the slices it completes smoothed into the
  // store. False, and nothing done, when its clipped voxels would exceed the budget.
  bool smooth(int k);
  // 8-bit slices: the auto iso's classes counted as they come (from the
  // second slice on, with the reach its z step gives).
  void count(int k, int reach_z);
  // The counts, when they are complete and of this reach.
  const NeighbourhoodCounts* counts(int reach_z) const {
    return counts_ && counts_->complete() && counts_->reach_z() == reach_z ? &*counts_ : nullptr;
  }
  void forget_counts() { counts_.reset(); }
  // Back to waiting unsmoothed: a new smoother, the smoothed slices
  // forgotten, the pixels the smoother held dropped (they are in the store).
  void abandon();
  // The step pass over the smoothed slices (the sample slices are the
  // slices, smoothed as the measurement smooths them), loading only the rows
  // the accumulator reads.
  void step_pass(threshold::StepAccumulator& acc);
  // The level known (the last slice in): slice j from the store, its
  // window's clip restoration added.
  std::vector<float> load(int j);
  // The stores, once nothing waits any more (let go with the measurer).
  void let_go_of_stores(std::vector<std::unique_ptr<SliceStore>>& into);
  void finish() { on_ = false; }

 private:
  void keep_row_ranges(int j, const std::vector<float>& smoothed);
  void drop_released();

  SliceTable& slices_;
  SliceIntake& intake_;
  Prefilter3D& prefilter_;
  bool on_ = false;
  std::unique_ptr<SliceStore> smoothed_store_;
  // Each smoothed slice's per-row smallest and largest values (before the
  // clip restoration), from which the step pass knows, once its window of
  // levels is, which rows of each slice it reads.
  std::unique_ptr<SliceStore> row_range_store_;
  std::vector<float> row_ranges_;  // one slice's: the minima, then the maxima
  // Not used (the slices are read back) if the whole stack's mean step gives another reach.
  std::optional<NeighbourhoodCounts> counts_;
  int next_ = 0;
  std::size_t clipped_ = 0;  // clipped voxels noted
};

}  // namespace pinhole::processing::mc
