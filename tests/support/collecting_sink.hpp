#pragma once
// Test helper: a frame sink that keeps every frame it is given, in order.

#include <mutex>
#include <string>
#include <vector>

#include "pinhole/acquisition/engine/frame_sink.hpp"

namespace pinhole::test {

class CollectingSink final : public acquisition::FrameSink {
 public:
  std::string name() const override { return "collect"; }
  void consume(const acquisition::FramePtr& f) override {
    std::lock_guard lock(mutex);
    frames.push_back(f);
  }
  std::mutex mutex;
  std::vector<acquisition::FramePtr> frames;
};

}  // namespace pinhole::test
