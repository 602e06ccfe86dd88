#include "event_follower.hpp"

#include <fmt/format.h>

#include <chrono>
#include <mutex>

#include "http_reply.hpp"

namespace pinhole::acquisition::daemon {

namespace {
// Quiet streams get a comment this often, so a departed client is noticed.
constexpr std::chrono::milliseconds kHeartbeat{1000};
using Clock = std::chrono::steady_clock;

std::string state_event(const nlohmann::json& status) {
  return fmt::format("event: state\ndata: {}\n\n",
                     status.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

// The one wake-up a follower has registered with its stream: a follower asked
// again before the stream moved (a heartbeat) replaces the callback instead of
// registering another, so a quiet stream does not collect them.
struct PendingWake {
  std::mutex mutex;
  std::function<void()> wake;
  bool registered = false;
};

class EventFollower : public BodySource {
 public:
  EventFollower(ScanService& service, std::string id, const std::atomic<bool>& stopping)
      : service_(service),
        id_(std::move(id)),
        stopping_(stopping),
        subscription_(service.subscribe(id_)),
        cursor_(subscription_.from) {
    service_.follower_joined();
  }
  ~EventFollower() override { service_.follower_left(); }

  Piece next() override {
    if (!snapshot_sent_) {
      snapshot_sent_ = true;
      last_sent_ = Clock::now();
      return {state_event(subscription_.snapshot), false};
    }
    if (stopping_) return {"", true};
    const EventStream::Text text = subscription_.events->text_from(cursor_);
    Piece piece;
    if (text.missed)
      piece.data += state_event(to_json(service_.status(id_)));  // in place of what was dropped
    piece.data += text.sse;
    cursor_ = text.next;
    piece.last = text.closed;
    if (piece.data.empty() && !piece.last && Clock::now() - last_sent_ >= kHeartbeat)
      piece.data = ": keep-alive\n\n";
    if (!piece.data.empty()) last_sent_ = Clock::now();
    return piece;
  }

  void wait_for_more(std::function<void()> wake) override {
    {
      std::lock_guard lock(pending_->mutex);
      pending_->wake = std::move(wake);
      if (pending_->registered) return;
      pending_->registered = true;
    }
    // Outside the lock: the stream calls back at once when it has moved already.
    subscription_.events->wake_when_past(cursor_, [weak = std::weak_ptr<PendingWake>(pending_)] {
      const auto pending = weak.lock();
      if (!pending) return;
      std::function<void()> wake;
      {
        std::lock_guard lock(pending->mutex);
        pending->registered = false;
        wake.swap(pending->wake);
      }
      if (wake) wake();
    });
  }

  std::chrono::milliseconds quiet_interval() const override { return kHeartbeat; }

 private:
  ScanService& service_;
  std::string id_;
  const std::atomic<bool>& stopping_;
  Subscription subscription_;
  std::uint64_t cursor_ = 0;
  bool snapshot_sent_ = false;
  Clock::time_point last_sent_;
  std::shared_ptr<PendingWake> pending_ = std::make_shared<PendingWake>();
};
}  // namespace

void follow_events(HttpResponse& res, ScanService& service, const std::string& id,
                   const std::atomic<bool>& stopping) {
  res.source = std::make_shared<EventFollower>(service, id, stopping);
  res.content_type = "text/event-stream";
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Accel-Buffering", "no");
}

}  // namespace pinhole::acquisition::daemon
