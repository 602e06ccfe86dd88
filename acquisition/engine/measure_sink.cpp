#include "pinhole/acquisition/engine/measure_sink.hpp"

#include <utility>

#include "pinhole/acquisition/engine/frame_slice.hpp"

namespace pinhole::acquisition {

namespace {
// Slices of pass 0: grid indices 0, n, 2n, ... for n passes.
int coarse_slices(const ScanPlan& plan) {
  return (plan.grid.slices + plan.passes.count - 1) / plan.passes.count;
}

// What the spill files of a channel measured with these settings grow to
// (0: it has none): the frames that wait, and, with gaussian-3d and an auto
// iso in a single pass, the smoothed slices as floats and each of their
// rows' smallest and largest value (live smoothing, processing/slice_store.hpp).
std::uint64_t spill_bytes_for(const ScanPlan& plan, int channel_index,
                              const processing::MeasureSettings& settings,
                              std::uint64_t multi_pass_budget) {
  const auto& detector = plan.channels.at(channel_index).detector;
  const std::uint64_t pixels = std::uint64_t(detector.roi.width) * detector.roi.height;
  const std::uint64_t frame = pixels * drivers::bytes_per_pixel(detector.format);
  if (plan.passes.count == 1) {
    if (settings.iso) return 0;
    const bool smoothed = settings.prefilter == processing::Prefilter::Gaussian3D;
    const std::uint64_t row_ranges = std::uint64_t(detector.roi.height) * 2 * sizeof(float);
    return std::uint64_t(plan.grid.slices) *
           (frame + (smoothed ? pixels * sizeof(float) + row_ranges : 0));
  }
  const std::uint64_t pass_one = frame * std::uint64_t(coarse_slices(plan));
  return pass_one > multi_pass_budget ? pass_one : 0;
}

// Frames that wait in the measurer: a single pass with iso auto holds every
// frame for the level; a multi-pass plan holds pass 1 for its neighbours from
// pass 2. In a spill file they cost no memory. For the single pass that is
// free (its whole measurement follows the last frame anyway); in a multi-pass
// scan each pass-2 frame then brings a pass-1 frame back and prepares it, so
// only a pass 1 over the budget goes there (spill_bytes_for() says which).
std::unique_ptr<processing::SliceStore> spill_store_for(const ScanPlan& plan, int channel_index,
                                                        const processing::MeasureSettings& settings,
                                                        const std::filesystem::path& directory,
                                                        std::uint64_t multi_pass_budget) {
  if (directory.empty() || spill_bytes_for(plan, channel_index, settings, multi_pass_budget) == 0)
    return nullptr;
  return processing::make_spill_store(directory);
}

// The coarse result is a preview: it never keeps a mesh.
processing::MeasureSettings coarse_settings(processing::MeasureSettings settings) {
  settings.keep_mesh = false;
  return settings;
}
}  // namespace

// The full grid's auto iso comes from pass 1 (every n-th slice of n passes):
// pass 2's slabs are then measured as they arrive, and the final result lands
// with the last frame instead of after a whole-stack pass. The same slices
// make the coarse grid's level, so both results use one iso.
processing::MeasureSettings live_measure_settings(const ScanPlan& plan, int channel_index) {
  processing::MeasureSettings settings = plan.channels.at(channel_index).measure_settings;
  if (!settings.iso && plan.passes.count > 1 && coarse_slices(plan) >= 2)
    settings.auto_iso_stride = plan.passes.count;
  return settings;
}

std::uint64_t measure_spill_bytes(const ScanPlan& plan,
                                  std::uint64_t multi_pass_held_in_memory_bytes) {
  std::uint64_t bytes = 0;
  for (int c = 0; c < int(plan.channels.size()); ++c) {
    if (plan.channels[std::size_t(c)].measure) {
      bytes +=
          spill_bytes_for(plan, c, live_measure_settings(plan, c), multi_pass_held_in_memory_bytes);
    }
  }
  return bytes;
}

processing::Grid MeasureSink::grid_of(const ScanPlan& plan, double pixel_x_um, double pixel_y_um,
                                      int slices) {
  const drivers::Roi& roi = plan.channels.front().detector.roi;
  return processing::Grid{static_cast<int>(roi.width), static_cast<int>(roi.height), slices,
                          pixel_x_um, pixel_y_um};
}

MeasureSink::MeasureSink(const ScanPlan& plan, int channel_index, double pixel_x_um,
                         double pixel_y_um, ResultCallback on_result,
                         const std::filesystem::path& spill_directory,
                         std::uint64_t multi_pass_held_in_memory_bytes, bool coarse_result)
    : channel_(plan.channels.at(channel_index).name),
      channel_index_(channel_index),
      pass_count_(plan.passes.count),
      settings_(live_measure_settings(plan, channel_index)),
      dividing_settings_(plan.channels.at(channel_index).dividing_cubes),
      local_operator_(plan.channels.at(channel_index).local_operator),
      on_result_(std::move(on_result)) {
  const processing::Grid grid = grid_of(plan, pixel_x_um, pixel_y_um, plan.grid.slices);
  if (dividing_settings_) {
    // A single pass with a numeric iso (the plan checks): nothing waits, no coarse grid.
    dividing_.emplace(grid, *dividing_settings_);
    return;
  }
  // The coarse and the full measurer of a parallel channel share their threads and buffers.
  const auto workers =
      settings_.threads > 1 ? std::make_shared<processing::MeasureWorkers>() : nullptr;
  full_.emplace(grid, settings_,
                spill_store_for(plan, channel_index, settings_, spill_directory,
                                multi_pass_held_in_memory_bytes),
                workers);
  full_->on_slabs_measured([this](int) { slabs_moved_ = true; });
  live_ = full_->measured_so_far();
  if (coarse_result && pass_count_ > 1 && coarse_slices(plan) >= 2) {
    coarse_measurer_.emplace(grid_of(plan, pixel_x_um, pixel_y_um, coarse_slices(plan)),
                             coarse_settings(plan.channels[channel_index].measure_settings),
                             nullptr, workers);
  }
}

void MeasureSink::consume(const FramePtr& frame) {
  if (frame->meta.channel_index != channel_index_) return;
  processing::SliceView view = slice_view_of(*frame);
  // What the measurers keep alive while they read the pixels: the frame, or
  // the filtered copy (outside the lock: it is the caller's own work).
  std::shared_ptr<const void> pixels = frame;
  if (local_operator_) {
    auto filtered = std::make_shared<std::vector<std::uint8_t>>(frame->pixels.size());
    processing::apply_local_operator(*local_operator_, view, filtered->data());
    view.data = filtered->data();
    pixels = std::move(filtered);
  }
  const auto& m = frame->meta;
  std::optional<processing::MeasurementResult> coarse_done, final_done;
  {
    std::lock_guard lock(mutex_);
    if (coarse_measurer_ && m.pass == 0) {
      coarse_measurer_->push(m.grid_index / pass_count_, m.z_readback_um, view, pixels);
      if (coarse_measurer_->complete()) {
        coarse_ = coarse_measurer_->result();
        coarse_done = coarse_;
        coarse_measurer_.reset();  // its slices are no longer needed
      }
    }
    if (dividing_) {
      dividing_->push(m.grid_index, m.z_readback_um, view);
      if (dividing_->complete() && !final_) {
        final_ = dividing_->result();
        final_at_ = std::chrono::steady_clock::now();
        final_done = final_;
      }
    } else {
      // The frames are immutable and shared: the measurers keep them, not copies.
      full_->push(m.grid_index, m.z_readback_um, view, pixels);
      if (std::exchange(slabs_moved_, false)) live_ = full_->measured_so_far();
      if (full_->complete() && !final_) {
        final_ = full_->result();
        final_at_ = std::chrono::steady_clock::now();
        final_done = final_;
      }
    }
  }
  if (on_result_ && coarse_done) on_result_(channel_, true, *coarse_done);
  if (on_result_ && final_done) on_result_(channel_, false, *final_done);
}

processing::MeasurementResult MeasureSink::snapshot() const {
  std::lock_guard lock(mutex_);
  if (final_) return *final_;
  return dividing_ ? dividing_->snapshot() : live_;
}

std::optional<processing::MeasurementResult> MeasureSink::coarse() const {
  std::lock_guard lock(mutex_);
  return coarse_;
}

std::optional<processing::MeasurementResult> MeasureSink::final_result() const {
  std::lock_guard lock(mutex_);
  return final_;
}

std::optional<std::chrono::steady_clock::time_point> MeasureSink::final_at() const {
  std::lock_guard lock(mutex_);
  return final_at_;
}

std::optional<processing::SurfaceMesh> MeasureSink::final_mesh() const {
  std::lock_guard lock(mutex_);
  if (!final_ || !settings_.keep_mesh || !full_) return std::nullopt;
  return full_->mesh();
}

}  // namespace pinhole::acquisition
