#include "event_follower.hpp"

#include <chrono>

#include <fmt/format.h>

namespace pinhole::acquisition::daemon {

namespace {
// Quiet streams get a comment this often, so a departed client is noticed.
constexpr std::chrono::milliseconds kHeartbeat{1000};

std::string state_event(const nlohmann::json& status) {
  return fmt::format("event: state\ndata: {}\n\n", status.dump());
}

struct Follower {
  ScanService& service;
  std::string id;
  const std::atomic<bool>& stopping;
  Subscription subscription;
  std::uint64_t cursor = 0;
  bool snapshot_sent = false;

  bool next(httplib::DataSink& sink) {
    if (!snapshot_sent) {
      snapshot_sent = true;
      cursor = subscription.from;
      const std::string first = state_event(subscription.snapshot);
      return sink.write(first.data(), first.size());
    }
    if (stopping) {
      sink.done();
      return true;
    }
    const EventStream::Batch batch = subscription.events->wait_from(cursor, kHeartbeat);
    std::string out;
    if (batch.missed) out += state_event(to_json(service.status(id)));  // in place of what was dropped
    for (const ScanEvent& e : batch.events) {
      out += to_sse(e);
      cursor = e.sequence + 1;
    }
    if (out.empty() && !batch.closed) out = ": keep-alive\n\n";
    if (!out.empty() && !sink.write(out.data(), out.size())) return false;
    if (batch.closed) sink.done();
    return true;
  }
};
}  // namespace

void follow_events(httplib::Response& res, ScanService& service, const std::string& id,
                   const std::atomic<bool>& stopping) {
  auto follower = std::make_shared<Follower>(Follower{service, id, stopping, service.subscribe(id)});
  service.follower_joined();
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Accel-Buffering", "no");
  res.set_chunked_content_provider(
      "text/event-stream",
      [follower](std::size_t, httplib::DataSink& sink) { return follower->next(sink); },
      [follower](bool) { follower->service.follower_left(); });
}

}  // namespace pinhole::acquisition::daemon
