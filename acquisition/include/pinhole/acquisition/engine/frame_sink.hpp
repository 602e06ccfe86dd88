#pragma once
// Where frames go once acquired: the stack writer, a measurer per channel, the
// live preview, progress. Each sink runs on its own thread behind the FrameBus.

#include <memory>
#include <string>

#include "pinhole/drivers/frame.hpp"

namespace pinhole::acquisition {

using FramePtr = std::shared_ptr<const drivers::Frame>;

enum class ScanState { Running, Completed, Cancelled, Failed };
std::string_view to_string(ScanState state);

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual std::string name() const = 0;
  // Called on the sink's thread, once per frame, in acquisition order.
  virtual void consume(const FramePtr& frame) = 0;
  // Called on the sink's thread after the last frame.
  virtual void finish(ScanState /*state*/) {}
};

}  // namespace pinhole::acquisition
