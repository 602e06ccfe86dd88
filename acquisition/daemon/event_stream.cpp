#include "pinhole/acquisition/daemon/event_stream.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace pinhole::acquisition::daemon {

std::string to_sse(const ScanEvent& event) {
  return fmt::format("id: {}\nevent: {}\ndata: {}\n\n", event.sequence, event.type, event.data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

EventStream::EventStream(std::size_t keep) : keep_(keep) {}

namespace {
void call_all(std::vector<std::function<void()>>& wakers) {
  for (auto& wake : wakers) wake();
}
}  // namespace

void EventStream::publish(std::string type, nlohmann::json data) {
  std::vector<std::function<void()>> wakers;
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    recent_.push_back({next_++, std::move(type), std::move(data)});
    recent_sse_.push_back(to_sse(recent_.back()));
    if (recent_.size() > keep_) {
      recent_.pop_front();
      recent_sse_.pop_front();
    }
    wakers.swap(wakers_);
  }
  changed_.notify_all();
  call_all(wakers);
}

void EventStream::close() {
  std::vector<std::function<void()>> wakers;
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
    wakers.swap(wakers_);
  }
  changed_.notify_all();
  call_all(wakers);
}

EventStream::Text EventStream::text_from(std::uint64_t from) const {
  std::lock_guard lock(mutex_);
  Text text;
  text.closed = closed_;
  text.next = std::max(from, next_);
  if (recent_.empty() || from >= next_) return text;
  if (from < recent_.front().sequence) {
    text.missed = true;
    from = recent_.front().sequence;
  }
  for (std::size_t i = static_cast<std::size_t>(from - recent_.front().sequence); i < recent_sse_.size(); ++i) {
    text.sse += recent_sse_[i];
  }
  return text;
}

void EventStream::wake_when_past(std::uint64_t from, std::function<void()> wake) const {
  {
    std::lock_guard lock(mutex_);
    if (next_ <= from && !closed_) {
      wakers_.push_back(std::move(wake));
      return;
    }
  }
  wake();
}

std::uint64_t EventStream::next_sequence() const {
  std::lock_guard lock(mutex_);
  return next_;
}

EventStream::Batch EventStream::wait_from(std::uint64_t from, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return next_ > from || closed_; });
  Batch batch;
  if (!recent_.empty() && from < recent_.front().sequence) {
    batch.missed = true;
    from = recent_.front().sequence;
  }
  for (const ScanEvent& e : recent_) {
    if (e.sequence >= from) batch.events.push_back(e);
  }
  batch.closed = closed_;
  return batch;
}

}  // namespace pinhole::acquisition::daemon
