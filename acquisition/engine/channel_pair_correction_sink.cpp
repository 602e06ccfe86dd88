#include "pinhole/acquisition/engine/channel_pair_correction_sink.hpp"

#include <stdexcept>

namespace pinhole::acquisition {

ChannelPairCorrectionSink::ChannelPairCorrectionSink(
    const ScanPlan& plan, std::array<int, 2> channels,
    std::array<std::shared_ptr<MeasureSink>, 2> measurers, ChannelPairCorrection correction)
    : channels_(channels),
      names_{plan.channels.at(static_cast<std::size_t>(channels[0])).name,
             plan.channels.at(static_cast<std::size_t>(channels[1])).name},
      measurers_(std::move(measurers)),
      correction_(std::move(correction)),
      order_(acquisition_order(plan.passes, plan.grid.slices)) {
  for (auto& p : planes_) p.assign(static_cast<std::size_t>(plan.grid.slices), nullptr);
}

void ChannelPairCorrectionSink::consume(const FramePtr& frame) {
  const int k = frame->meta.channel_index == channels_[0]   ? 0
                : frame->meta.channel_index == channels_[1] ? 1
                                                            : -1;
  if (k < 0 || forwarded_) return;
  auto& slot =
      planes_[static_cast<std::size_t>(k)].at(static_cast<std::size_t>(frame->meta.grid_index));
  if (!slot) ++received_[static_cast<std::size_t>(k)];
  slot = frame;
  arrival_.push_back(frame);
  const int slices = static_cast<int>(planes_[0].size());
  if (received_[0] == slices && received_[1] == slices) correct_and_forward();
}

void ChannelPairCorrectionSink::finish(ScanState) {
  if (forwarded_) return;
  forward(arrival_);
  std::lock_guard lock(mutex_);
  record_ = {{"applied", false}, {"reason", "the scan ended before both channels were complete"}};
}

void ChannelPairCorrectionSink::correct_and_forward() {
  std::array<std::vector<const drivers::Frame*>, 2> raw;
  for (std::size_t c = 0; c < 2; ++c)
    for (const FramePtr& f : planes_[c]) raw[c].push_back(f.get());
  processing::ChannelStack a = channel_stack_of(raw[0]), b = channel_stack_of(raw[1]);
  nlohmann::json record;
  try {
    record = correct_channel_pair(a, b, names_, correction_, {order_, order_});
    record["applied"] = true;
  } catch (const std::invalid_argument& e) {
    // Measured as acquired, and the report says why.
    forward(arrival_);
    std::lock_guard lock(mutex_);
    record_ = {{"applied", false}, {"reason", e.what()}};
    return;
  }
  std::vector<FramePtr> corrected;
  corrected.reserve(arrival_.size());
  for (const FramePtr& f : arrival_) {
    auto copy = std::make_shared<drivers::Frame>(*f);
    const bool first = f->meta.channel_index == channels_[0];
    store_plane(first ? a : b, f->meta.grid_index, *copy);
    corrected.push_back(std::move(copy));
  }
  forward(corrected);
  std::lock_guard lock(mutex_);
  record_ = std::move(record);
}

void ChannelPairCorrectionSink::forward(const std::vector<FramePtr>& frames) {
  forwarded_ = true;
  for (const FramePtr& f : frames) {
    measurers_[f->meta.channel_index == channels_[0] ? 0 : 1]->consume(f);
  }
  arrival_.clear();
  for (auto& p : planes_) p.assign(p.size(), nullptr);
}

nlohmann::json ChannelPairCorrectionSink::record() const {
  std::lock_guard lock(mutex_);
  return record_;
}

}  // namespace pinhole::acquisition
