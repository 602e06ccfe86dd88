#include "pinhole/acquisition/engine/provisional_measurer.hpp"

#include <cmath>
#include <vector>

#include "pinhole/acquisition/engine/frame_slice.hpp"
#include "pinhole/processing/estimate_iso.hpp"

namespace pinhole::acquisition {

namespace {
// A new estimate moves the level less than this fraction of the step between
// background and plateau: the slices measured at the old one stay.
constexpr double kLevelTolerance = 0.02;
// The first estimate needs this many slices; later ones wait until the slices
// have grown by half, so estimating costs a few times the slices, not their square.
constexpr int kFirstEstimateSlices = 4;
// Plateau minus background, in standard deviations of the background, below
// which the slices seen hold no object to take a level from.
constexpr double kMinContrastToNoise = 8.0;
}  // namespace

ProvisionalMeasurer::ProvisionalMeasurer(processing::Grid grid,
                                         processing::MeasureSettings settings, int passes)
    : grid_(grid), settings_(std::move(settings)), passes_(std::max(1, passes)) {
  settings_.keep_mesh = false;
  settings_.threads = 1;
  settings_.auto_iso_stride = 1;
}

void ProvisionalMeasurer::add(const FramePtr& frame) {
  if (frame->meta.pass != 0) return;
  const int index = frame->meta.grid_index / passes_;
  if (index < 0 || index >= grid_.depth || held_.count(index)) return;
  held_.emplace(index, frame);
  held_bytes_ += frame->pixels.size();
}

bool ProvisionalMeasurer::estimate_due() const {
  const int seen = slices_seen();
  if (seen < kFirstEstimateSlices) return false;
  if (!iso_) return seen >= estimated_from_ + std::max(1, estimated_from_ / 4);
  return 2 * seen >= 3 * estimated_from_ && seen > estimated_from_;
}

void ProvisionalMeasurer::estimate() {
  std::vector<processing::SliceView> views;
  views.reserve(held_.size());
  for (const auto& [index, frame] : held_) views.push_back(slice_view_of(*frame));
  estimated_from_ = slices_seen();
  const processing::IsoEstimate e = processing::estimate_iso(views);
  const double span = std::abs(e.plateau - e.background);
  // Slices of background alone have two "phases" of noise: no object yet, no level.
  if (!e.valid || span < kMinContrastToNoise * std::sqrt(std::max(1.0, e.background_variance)))
    return;
  if (iso_ && std::abs(e.iso - *iso_) <= kLevelTolerance * span) return;
  iso_ = e.iso;
  settings_.iso = e.iso;
  measurer_.emplace(grid_, settings_);
  pushed_.clear();
}

bool ProvisionalMeasurer::step() {
  if (estimate_due()) {
    estimate();
    return true;
  }
  if (!measurer_) return false;
  for (const auto& [index, frame] : held_) {
    if (pushed_.count(index)) continue;
    measurer_->push(index, frame->meta.z_readback_um, slice_view_of(*frame), frame);
    pushed_.insert(index);
    return true;
  }
  return false;
}

std::optional<processing::MeasurementResult> ProvisionalMeasurer::result() const {
  if (!measurer_) return std::nullopt;
  return measurer_->measured_so_far();
}

}  // namespace pinhole::acquisition
