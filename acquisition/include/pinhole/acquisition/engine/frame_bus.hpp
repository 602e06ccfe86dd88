#pragma once
// Fans frames out to sinks through bounded queues, one worker thread per sink.
//
// Lossless sinks (writer, measurers) never lose a frame: when one's queue is
// full, publish() waits for it and counts the wait. Only a LatestOnly sink
// (the preview) may skip frames, and each skip is counted. A lossless sink that
// takes no frame for stall_timeout_s while its queue is full is declared
// failed ("stalled"), so a hung disk or consumer ends the scan instead of
// hanging it; a slow one only makes publish() wait.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "pinhole/acquisition/engine/frame_sink.hpp"

namespace pinhole::acquisition {

enum class DeliveryPolicy { Lossless, LatestOnly };

// publish() found a lossless sink failed (it threw, or stalled): the frame cannot be kept.
class SinkFailure : public std::runtime_error {
 public:
  SinkFailure(std::string sink, const std::string& error, bool disk_full);
  const std::string& sink() const { return sink_; }
  // The sink failed for want of disk space (it threw processing::DiskFull).
  bool disk_full() const { return disk_full_; }

 private:
  std::string sink_;
  bool disk_full_ = false;
};

struct SinkCounters {
  std::string sink;
  std::uint64_t received = 0;
  std::uint64_t processed = 0;
  std::uint64_t dropped = 0;
  std::uint64_t waits = 0;         // publishes that had to wait for this sink
  std::size_t queue_high_water = 0;
  std::string error;               // what the sink threw, if it failed
  bool disk_full = false;          // it threw processing::DiskFull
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

  // How long a full lossless queue may go without its sink taking a frame.
  void set_stall_timeout_s(double seconds) { stall_timeout_s_ = seconds; }

 private:
  struct Lane;
  static void run(Lane& lane);
  // Shared with each worker, so a worker stuck in a stalled sink can be left
  // behind by close() without touching freed memory.
  std::vector<std::shared_ptr<Lane>> lanes_;
  bool started_ = false;
  bool closed_ = false;
  double stall_timeout_s_ = 120.0;
};

}  // namespace pinhole::acquisition
