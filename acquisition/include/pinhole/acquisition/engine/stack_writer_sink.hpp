#pragma once
// Writes every frame of a scan into one OME-TIFF as it arrives. A write that
// fails for want of space (ENOSPC, EDQUOT, EFBIG) throws processing::DiskFull
// ("disk full ..."), so the engine and the report can name the fault.

#include <filesystem>
#include <memory>

#include "pinhole/acquisition/engine/frame_sink.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/stack_layout.hpp"

namespace pinhole::acquisition {

// The stack a plan makes: size, channels, calibration, and each measured
// channel's live_measure_settings() for re-measuring (of a plan whose
// blur_correction: psf the instrument has filled in, as run_scan() does).
StackLayout stack_layout_of(const ScanPlan& plan, double pixel_um);
// Where a channel's blur_sigma_um comes from: "instrument-psf", "plan" or "none".
std::string blur_sigma_source(const ChannelPlan& channel);
// Whether the plan's stack is written as BigTIFF: when its planned size
// (planes x width x height x bytes, plus the metadata) passes what classic TIFF
// addresses, or `classic_limit_bytes` in tests.
bool plan_needs_bigtiff(const ScanPlan& plan, std::uint64_t classic_limit_bytes = kClassicTiffLimitBytes);
// Bytes a scan needs free before it starts: the acquisition-order file, the
// z-ordered copy close() makes of it (both exist for a moment), the report,
// and the measurers' spill files (measure_spill_bytes()).
std::uint64_t planned_scan_bytes(const ScanPlan& plan, double pixel_um);
inline constexpr std::size_t kReportReserveBytes = 1 << 20;

class StackWriterSink final : public FrameSink {
 public:
  StackWriterSink(std::filesystem::path path, const ScanPlan& plan, double pixel_um,
                  OmeTiffWriterOptions options = {});
  ~StackWriterSink() override;

  std::string name() const override { return "stack-writer"; }
  void consume(const FramePtr& frame) override;
  void finish(ScanState state) override;
  int planes_written() const { return planes_written_; }
  const std::filesystem::path& partial_path() const;  // where the planes are until finish()
  bool bigtiff() const;

 private:
  std::unique_ptr<OmeTiffWriter> writer_;
  int planes_written_ = 0;
  std::uint64_t last_plane_bytes_ = 0;
};

}  // namespace pinhole::acquisition
