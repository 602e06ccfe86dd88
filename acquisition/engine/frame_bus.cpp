#include "pinhole/acquisition/engine/frame_bus.hpp"

#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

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

struct FrameBus::Lane {
  std::shared_ptr<FrameSink> sink;
  DeliveryPolicy policy;
  std::size_t capacity;
  mutable std::mutex mutex;
  std::condition_variable changed;
  std::deque<FramePtr> queue;
  bool closing = false;
  bool failed = false;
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
  auto lane = std::make_unique<Lane>();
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
    Lane* l = lane.get();
    l->worker = std::thread([this, l] { run(*l); });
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
    if (lane.failed) continue;  // keep draining so publishers never block on a dead sink
    try {
      lane.sink->consume(frame);
      std::lock_guard lock(lane.mutex);
      ++lane.counters.processed;
    } catch (const std::exception& e) {
      spdlog::error("sink {} failed: {}", lane.counters.sink, e.what());
      std::lock_guard lock(lane.mutex);
      lane.failed = true;
      lane.counters.error = e.what();
    }
  }
  try {
    lane.sink->finish(lane.final_state);
  } catch (const std::exception& e) {
    spdlog::error("sink {} failed to finish: {}", lane.counters.sink, e.what());
    std::lock_guard lock(lane.mutex);
    lane.failed = true;
    if (lane.counters.error.empty()) lane.counters.error = e.what();
  }
}

void FrameBus::publish(const FramePtr& frame) {
  if (!started_ || closed_) throw std::logic_error("FrameBus: publish outside start()/close()");
  for (auto& lane_ptr : lanes_) {
    Lane& lane = *lane_ptr;
    std::unique_lock lock(lane.mutex);
    if (lane.failed && lane.policy == DeliveryPolicy::Lossless) {
      throw std::runtime_error(fmt::format("sink {} failed: {}", lane.counters.sink, lane.counters.error));
    }
    ++lane.counters.received;
    if (lane.policy == DeliveryPolicy::LatestOnly) {
      while (lane.queue.size() >= lane.capacity) {
        lane.queue.pop_front();
        ++lane.counters.dropped;
      }
    } else if (lane.queue.size() >= lane.capacity) {
      ++lane.counters.waits;
      lane.changed.wait(lock, [&] { return lane.queue.size() < lane.capacity || lane.failed; });
      if (lane.failed) {
        throw std::runtime_error(fmt::format("sink {} failed: {}", lane.counters.sink, lane.counters.error));
      }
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
    if (lane->worker.joinable()) lane->worker.join();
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
