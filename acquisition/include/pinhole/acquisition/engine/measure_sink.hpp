#pragma once
// Streams one channel's frames into the marching-cubes measurer as they arrive
// (or, when the plan says `method: dividing-cubes`, the dividing-cubes one),
// through the plan's local operator first when it names one.
//
// A multi-pass scan also feeds pass 0 into a second measurer on the coarse grid,
// whose result is ready the moment pass 0 ends; the full-grid result is final
// the moment the last frame of the channel lands.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>

#include "pinhole/acquisition/engine/frame_sink.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/processing/dividing_cubes.hpp"
#include "pinhole/processing/streaming_measurer.hpp"

namespace pinhole::acquisition {

// Past this, a multi-pass scan's pass 1 waits for pass 2 in a spill file, not
// in memory (see MeasureSink's constructor).
inline constexpr std::uint64_t kMultiPassHeldInMemoryBytes = std::uint64_t(256) << 20;

// The disk the measurers' spill files of a scan may take (at most; with the
// out directory given): frames that wait for the level or for pass 2, and a
// single pass's smoothed slices.
std::uint64_t measure_spill_bytes(
    const ScanPlan& plan,
    std::uint64_t multi_pass_held_in_memory_bytes = kMultiPassHeldInMemoryBytes);

// The settings a channel's full-grid result is measured with: the plan's, and
// for an auto iso in a multi-pass scan the pass count as auto_iso_stride (the
// level from pass 1). The stack records them (stack_layout_of).
processing::MeasureSettings live_measure_settings(const ScanPlan& plan, int channel_index);

class MeasureSink final : public FrameSink {
 public:
  using ResultCallback = std::function<void(const std::string& channel, bool coarse,
                                            const processing::MeasurementResult&)>;

  // spill_directory: where frames that wait in the measurer go, instead of
  // memory that grows with the slice count (an unlinked file, gone when the
  // channel is complete): in a single-pass scan with `iso: auto` every frame
  // waits for the level; in a multi-pass scan pass 1 waits for pass 2, which
  // goes there once it passes multi_pass_held_in_memory_bytes (below, memory
  // keeps pass 2 fast). Empty: always in memory.
  // coarse_result: false skips the multi-pass coarse measurer (nobody waits for it).
  MeasureSink(const ScanPlan& plan, int channel_index, double pixel_x_um, double pixel_y_um,
              ResultCallback on_result = {}, const std::filesystem::path& spill_directory = {},
              std::uint64_t multi_pass_held_in_memory_bytes = kMultiPassHeldInMemoryBytes,
              bool coarse_result = true);

  std::string name() const override { return "measure:" + channel_; }
  void consume(const FramePtr& frame) override;

  const std::string& channel() const { return channel_; }
  // What the full-grid measurer runs with (the plan's, plus the pass-1 auto iso).
  const processing::MeasureSettings& settings() const { return settings_; }
  // Set when the channel is measured with dividing cubes.
  const std::optional<processing::DividingCubesSettings>& dividing_cubes() const {
    return dividing_settings_;
  }
  // Thread-safe views for progress and reports.
  processing::MeasurementResult snapshot() const;
  std::optional<processing::MeasurementResult> coarse() const;
  std::optional<processing::MeasurementResult> final_result() const;
  // The final surface, when the channel keeps its mesh (measure: mesh: true)
  // and the stack is complete; empty otherwise.
  std::optional<processing::SurfaceMesh> final_mesh() const;
  // Wall time the final result was ready (scan.timings in the report).
  std::optional<std::chrono::steady_clock::time_point> final_at() const;

  static processing::Grid grid_of(const ScanPlan& plan, double pixel_x_um, double pixel_y_um,
                                  int slices);

 private:
  std::string channel_;
  int channel_index_;
  int pass_count_;
  processing::MeasureSettings settings_;
  std::optional<processing::DividingCubesSettings> dividing_settings_;
  std::optional<processing::LocalOperator> local_operator_;
  ResultCallback on_result_;
  mutable std::mutex mutex_;
  std::optional<processing::StreamingMeasurer> full_;  // one of these two
  std::optional<processing::DividingCubesMeasurer> dividing_;
  std::optional<processing::StreamingMeasurer> coarse_measurer_;
  std::optional<processing::MeasurementResult> coarse_;
  // What is measured so far, refreshed when a push measures further slabs
  // (the measurer's listener): reading it changes nothing.
  processing::MeasurementResult live_;
  bool slabs_moved_ = false;
  std::optional<processing::MeasurementResult> final_;
  std::optional<std::chrono::steady_clock::time_point> final_at_;
};

}  // namespace pinhole::acquisition
