#pragma once
// Writes every frame of a scan into one OME-TIFF as it arrives.

#include <filesystem>
#include <memory>

#include "pinhole/acquisition/engine/frame_sink.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"

namespace pinhole::acquisition {

class OmeTiffWriter;

class StackWriterSink final : public FrameSink {
 public:
  StackWriterSink(std::filesystem::path path, const ScanPlan& plan, double pixel_um);
  ~StackWriterSink() override;

  std::string name() const override { return "stack-writer"; }
  void consume(const FramePtr& frame) override;
  void finish(ScanState state) override;
  int planes_written() const { return planes_written_; }

 private:
  std::unique_ptr<OmeTiffWriter> writer_;
  int planes_written_ = 0;
};

}  // namespace pinhole::acquisition
