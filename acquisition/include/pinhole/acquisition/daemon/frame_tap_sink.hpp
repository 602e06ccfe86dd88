#pragma once
// The daemon's sink on the frame bus: hands every frame (a shared pointer, no
// copy) to a callback that keeps the latest one per channel and announces the
// slice. Lossless, so the scan report counts no drops, and cheap enough that
// the bus never waits for it.

#include <functional>
#include <string>

#include "pinhole/acquisition/engine/frame_sink.hpp"

namespace pinhole::acquisition::daemon {

class FrameTapSink final : public FrameSink {
 public:
  explicit FrameTapSink(std::function<void(const FramePtr&)> on_frame) : on_frame_(std::move(on_frame)) {}
  std::string name() const override { return "daemon"; }
  void consume(const FramePtr& frame) override { on_frame_(frame); }

 private:
  std::function<void(const FramePtr&)> on_frame_;
};

}  // namespace pinhole::acquisition::daemon
