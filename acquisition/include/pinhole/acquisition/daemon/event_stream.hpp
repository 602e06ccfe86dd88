#pragma once
// The events of one scan, numbered, for server-sent-event followers.
//
// Publishers append; followers wait for the events after the last one they
// saw. Only the newest `keep` events are held: a follower that falls further
// behind is told it missed some (it then gets a fresh state snapshot instead),
// so one slow client can neither stall the scan nor grow memory.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pinhole::acquisition::daemon {

struct ScanEvent {
  std::uint64_t sequence = 0;
  std::string type;  // state, slice, measurement, error
  nlohmann::json data;
};

// "id: N\nevent: TYPE\ndata: JSON\n\n" (the JSON is one line).
std::string to_sse(const ScanEvent& event);

class EventStream {
 public:
  explicit EventStream(std::size_t keep = 1024);

  void publish(std::string type, nlohmann::json data);
  // No more events will come (the scan ended, or the daemon stops).
  void close();
  std::uint64_t next_sequence() const;

  struct Batch {
    std::vector<ScanEvent> events;
    bool missed = false;  // events from `from` on were already discarded
    bool closed = false;  // the stream is closed and `events` holds the last ones
  };
  // Events numbered `from` and later; waits up to `timeout` when there are none yet.
  Batch wait_from(std::uint64_t from, std::chrono::milliseconds timeout) const;
  // The same events as server-sent-event text, made once when each was
  // published (so a hundred followers do not each serialise every event), and
  // the sequence number to ask from next. Never waits.
  struct Text {
    std::string sse;
    std::uint64_t next = 0;
    bool missed = false;
    bool closed = false;
  };
  Text text_from(std::uint64_t from) const;
  // Calls `wake` once, without the stream's lock held, as soon as there is an
  // event numbered `from` or later or the stream is closed (at once if so
  // already): for followers that must not hold a thread while they wait.
  void wake_when_past(std::uint64_t from, std::function<void()> wake) const;

 private:
  std::size_t keep_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  mutable std::vector<std::function<void()>> wakers_;
  std::deque<ScanEvent> recent_;
  std::deque<std::string> recent_sse_;  // to_sse of recent_, element for element
  std::uint64_t next_ = 0;
  bool closed_ = false;
};

}  // namespace pinhole::acquisition::daemon
