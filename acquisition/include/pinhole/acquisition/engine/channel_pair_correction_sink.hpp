#pragma once
// Stands between the frame bus and the measurers of a chondron plan's two
// channels when the plan corrects them (`chondron: {unmixing: ...,
// bleach_normalisation: ...}`): it keeps every frame of both channels, and
// once both are complete corrects them (channel_pair_correction.hpp) and hands
// the corrected frames to the two measurers in acquisition order. The stack
// on disk keeps the raw frames. A scan that ends early gets its frames
// measured as they are, and the record says the corrections were not applied.

#include <array>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <vector>

#include "pinhole/acquisition/engine/channel_pair_correction.hpp"
#include "pinhole/acquisition/engine/frame_sink.hpp"
#include "pinhole/acquisition/engine/measure_sink.hpp"

namespace pinhole::acquisition {

class ChannelPairCorrectionSink final : public FrameSink {
 public:
  // `channels`: the plan's channel indices of the two measurers, in the same order.
  ChannelPairCorrectionSink(const ScanPlan& plan, std::array<int, 2> channels,
                            std::array<std::shared_ptr<MeasureSink>, 2> measurers,
                            ChannelPairCorrection correction);

  std::string name() const override { return "correct:" + names_[0] + "+" + names_[1]; }
  void consume(const FramePtr& frame) override;
  void finish(ScanState state) override;

  // What was done (correct_channel_pair()'s record), or why nothing was.
  nlohmann::json record() const;

 private:
  void correct_and_forward();
  void forward(const std::vector<FramePtr>& frames);

  std::array<int, 2> channels_;
  std::array<std::string, 2> names_;
  std::array<std::shared_ptr<MeasureSink>, 2> measurers_;
  ChannelPairCorrection correction_;
  AcquisitionOrder order_;
  std::array<std::vector<FramePtr>, 2> planes_;  // by grid index
  std::array<int, 2> received_{0, 0};
  std::vector<FramePtr> arrival_;
  bool forwarded_ = false;
  mutable std::mutex mutex_;
  nlohmann::json record_;
};

}  // namespace pinhole::acquisition
