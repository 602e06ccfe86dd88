#pragma once
// Fans frames out to sinks through bounded queues, one worker thread per sink.
//
// Lossless sinks (writer, measurers) never lose a frame: when one's queue is
// full, publish() waits for it and counts the wait. Only a LatestOnly sink
// (the preview) may skip frames, and each skip is counted.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pinhole/acquisition/engine/frame_sink.hpp"

namespace pinhole::acquisition {

enum class DeliveryPolicy { Lossless, LatestOnly };

struct SinkCounters {
  std::string sink;
  std::uint64_t received = 0;
  std::uint64_t processed = 0;
  std::uint64_t dropped = 0;
  std::uint64_t waits = 0;         // publishes that had to wait for this sink
  std::size_t queue_high_water = 0;
  std::string error;               // what the sink threw, if it failed
};

class FrameBus {
 public:
  FrameBus();
  FrameBus(const FrameBus&) = delete;
  FrameBus& operator=(const FrameBus&) = delete;
  ~FrameBus();

  void add_sink(std::shared_ptr<FrameSink> sink, DeliveryPolicy policy, std::size_t capacity = 8);
  // Starts the workers; call once before the first publish.
  void start();
  // Hands the frame to every sink. Throws when a lossless sink has failed, so
  // the engine stops instead of acquiring data that cannot be stored.
  void publish(const FramePtr& frame);
  // Drains the queues, calls finish(state) on every sink and joins the workers.
  void close(ScanState state);

  std::vector<SinkCounters> counters() const;

 private:
  struct Lane;
  void run(Lane& lane);
  std::vector<std::unique_ptr<Lane>> lanes_;
  bool started_ = false;
  bool closed_ = false;
};

}  // namespace pinhole::acquisition
