#include "pinhole/acquisition/engine/frame_bus.hpp"

#include <chrono>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "pinhole/processing/disk_full.hpp"

namespace pinhole::acquisition {

std::string_view to_string(ScanState state) {
  switch (state) {
    case ScanState::Running: return "running";
    case ScanState::Completed: return "completed";
    case ScanState::Cancelled: return "cancelled";
    case ScanState::Failed: return "failed";
  }
  return "unknown";
}

SinkFailure::SinkFailure(std::string sink, const std::string& error, bool disk_full)
    : std::runtime_error(fmt::format("sink {} failed: {}", sink, error)),
      sink_(std::move(sink)),
      disk_full_(disk_full) {}

struct FrameBus::Lane {
  std::shared_ptr<FrameSink> sink;
  DeliveryPolicy policy;
  std::size_t capacity;
  mutable std::mutex mutex;
  std::condition_variable changed;
  std::deque<FramePtr> queue;
  bool closing = false;
  bool failed = false;
  bool stalled = false;
  bool done = false;  // the worker has returned from finish()
  ScanState final_state = ScanState::Completed;
  SinkCounters counters;
  std::thread worker;
};

FrameBus::FrameBus() = default;

FrameBus::~FrameBus() {
  if (started_ && !closed_) close(ScanState::Failed);
}

void FrameBus::add_sink(std::shared_ptr<FrameSink> sink, DeliveryPolicy policy,
                        std::size_t capacity) {
  if (started_) throw std::logic_error("FrameBus: sinks must be added before start()");
  auto lane = std::make_shared<Lane>();
  lane->counters.sink = sink->name();
  lane->sink = std::move(sink);
  lane->policy = policy;
  lane->capacity = std::max<std::size_t>(1, capacity);
  lanes_.push_back(std::move(lane));
}

void FrameBus::start() {
  if (started_) return;
  started_ = true;
  for (auto& lane : lanes_) {
    lane->worker = std::thread([l = lane] { run(*l); });
  }
}

void FrameBus::run(Lane& lane) {
  for (;;) {
    FramePtr frame;
    {
      std::unique_lock lock(lane.mutex);
      lane.changed.wait(lock, [&] { return !lane.queue.empty() || lane.closing; });
      if (lane.queue.empty()) break;
      frame = std::move(lane.queue.front());
      lane.queue.pop_front();
    }
    lane.changed.notify_all();  // a publisher may be waiting for room
    {
      std::lock_guard lock(lane.mutex);
      if (lane.failed) continue;  // keep draining so publishers never block on a dead sink
    }
    try {
      lane.sink->consume(frame);
      std::lock_guard lock(lane.mutex);
      ++lane.counters.processed;
    } catch (const std::exception& e) {
      spdlog::error("sink {} failed: {}", lane.counters.sink, e.what());
      std::lock_guard lock(lane.mutex);
      lane.failed = true;
      lane.counters.error = e.what();
      lane.counters.disk_full = dynamic_cast<const processing::DiskFull*>(&e) != nullptr;
    }
  }
  try {
    lane.sink->finish(lane.final_state);
  } catch (const std::exception& e) {
    spdlog::error("sink {} failed to finish: {}", lane.counters.sink, e.what());
    std::lock_guard lock(lane.mutex);
    lane.failed = true;
    if (lane.counters.error.empty()) {
      lane.counters.error = e.what();
      lane.counters.disk_full = dynamic_cast<const processing::DiskFull*>(&e) != nullptr;
    }
  }
  {
    std::lock_guard lock(lane.mutex);
    lane.done = true;
  }
  lane.changed.notify_all();
}

void FrameBus::publish(const FramePtr& frame) {
  if (!started_ || closed_) throw std::logic_error("FrameBus: publish outside start()/close()");
  for (auto& lane_ptr : lanes_) {
    Lane& lane = *lane_ptr;
    std::unique_lock lock(lane.mutex);
    if (lane.failed && lane.policy == DeliveryPolicy::Lossless) {
      throw SinkFailure(lane.counters.sink, lane.counters.error, lane.counters.disk_full);
    }
    ++lane.counters.received;
    if (lane.policy == DeliveryPolicy::LatestOnly) {
      while (lane.queue.size() >= lane.capacity) {
        lane.queue.pop_front();
        ++lane.counters.dropped;
      }
    } else if (lane.queue.size() >= lane.capacity) {
      ++lane.counters.waits;
      // Progress is measured by frames taken from the queue, so a slow sink never times out.
      for (;;) {
        const std::uint64_t taken = lane.counters.processed;
        const bool room = lane.changed.wait_for(lock, std::chrono::duration<double>(stall_timeout_s_), [&] {
          return lane.queue.size() < lane.capacity || lane.failed || lane.counters.processed != taken;
        });
        if (lane.queue.size() < lane.capacity || lane.failed) break;
        if (!room) {
          lane.failed = lane.stalled = true;
          lane.counters.error = fmt::format("stalled: took no frame for {} s with its queue of {} full",
                                            stall_timeout_s_, lane.capacity);
          spdlog::error("sink {} {}", lane.counters.sink, lane.counters.error);
          break;
        }
      }
      if (lane.failed) throw SinkFailure(lane.counters.sink, lane.counters.error, lane.counters.disk_full);
    }
    lane.queue.push_back(frame);
    lane.counters.queue_high_water = std::max(lane.counters.queue_high_water, lane.queue.size());
    lock.unlock();
    lane.changed.notify_all();
  }
}

void FrameBus::close(ScanState state) {
  if (closed_) return;
  closed_ = true;
  for (auto& lane : lanes_) {
    {
      std::lock_guard lock(lane->mutex);
      lane->closing = true;
      lane->final_state = state;
    }
    lane->changed.notify_all();
  }
  for (auto& lane : lanes_) {
    if (!lane->worker.joinable()) continue;
    std::unique_lock lock(lane->mutex);
    if (lane->stalled &&
        !lane->changed.wait_for(lock, std::chrono::duration<double>(stall_timeout_s_), [&] { return lane->done; })) {
      // Joining would hang the caller on the stalled sink; it finishes on its own, if ever.
      spdlog::error("sink {} still stalled at close; leaving its worker behind", lane->counters.sink);
      lock.unlock();
      lane->worker.detach();
      continue;
    }
    lock.unlock();
    lane->worker.join();
  }
}

std::vector<SinkCounters> FrameBus::counters() const {
  std::vector<SinkCounters> out;
  for (const auto& lane : lanes_) {
    std::lock_guard lock(lane->mutex);
    out.push_back(lane->counters);
  }
  return out;
}

}  // namespace pinhole::acquisition
