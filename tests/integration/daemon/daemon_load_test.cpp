// 20 clients polling status and the latest frame and 5 following events while a
// dual-pass scan runs: the scan drops nothing and every answer is well formed.
#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "daemon_process.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;

TEST(DaemonLoad, TwentyPollersAndFiveFollowersDuringADualPassScan) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  constexpr int kSlices = 80;
  const std::string id = submit(client, small_plan("load", kSlices, 2));
  // The followers must be there for the whole scan (the simulator outruns
  // their connecting): hold it at its first slice until all five have joined.
  follow(daemon.url(), id, [](const ReceivedEvent& e) { return e.type == "slice"; });
  const auto paused = client.Post("/api/v1/scans/" + id + "/pause", "", "application/json");
  ASSERT_TRUE(paused);
  ASSERT_EQ(paused->status, 200) << paused->body;

  std::atomic<bool> scan_over{false};
  std::atomic<int> answers{0}, malformed{0}, pngs{0};
  std::vector<std::thread> pollers;
  for (int i = 0; i < 20; ++i) {
    pollers.emplace_back([&, i] {
      httplib::Client c("127.0.0.1", daemon.port());
      c.set_read_timeout(30);
      while (!scan_over) {
        const auto status = c.Get("/api/v1/scans/" + id);
        const json s = status ? json::parse(status->body, nullptr, false) : json();
        if (!status || status->status != 200 || s.is_discarded() || !s.contains("state")) ++malformed;
        else ++answers;
        if (s.is_object() && s.value("state", "") != "running" && s.value("state", "") != "queued") scan_over = true;
        const auto frame = c.Get("/api/v1/scans/" + id + "/frames/latest" + (i % 2 ? "?channel=red" : ""));
        if (!frame) ++malformed;
        else if (frame->status == 200 && frame->body.compare(0, 4, "\x89PNG") == 0) ++pngs;
        else if (frame->status != 404 || json::parse(frame->body, nullptr, false).is_discarded()) ++malformed;
      }
    });
  }
  std::vector<std::vector<ReceivedEvent>> followed(5);
  std::vector<std::thread> followers;
  for (int i = 0; i < 5; ++i) followers.emplace_back([&, i] { followed[i] = follow(daemon.url(), id); });
  // (EXPECT, not ASSERT: the threads must still be joined.)
  int tries = 0;
  while (tries < 500 && client.Get("/api/v1/metrics")->body.find("pinhole_event_followers 5\n") == std::string::npos) {
    ++tries;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_LT(tries, 500) << "the followers never joined";
  const auto resumed = client.Post("/api/v1/scans/" + id + "/resume", "", "application/json");
  EXPECT_TRUE(resumed && resumed->status == 200);
  for (auto& t : followers) t.join();
  scan_over = true;
  for (auto& t : pollers) t.join();

  const json report = json_of(client.Get("/api/v1/scans/" + id + "/report"));
  EXPECT_EQ(report["scan"]["state"], "completed");
  EXPECT_EQ(report["scan"]["frames_acquired"], kSlices);
  ASSERT_TRUE(report["scan"]["counters"].is_array() && !report["scan"]["counters"].empty()) << report.dump();
  for (const auto& c : report["scan"]["counters"]) {
    EXPECT_EQ(c["dropped"], 0) << c.dump();
    EXPECT_EQ(c["processed"], kSlices) << c.dump();
  }
  EXPECT_EQ(malformed, 0);
  EXPECT_GT(answers, 20);
  EXPECT_GT(pngs, 0);
  for (const auto& events : followed) {
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.front().type, "state");
    EXPECT_EQ(events.back().data["state"], "done");
    bool coarse = false, final_measurement = false;
    for (const auto& e : events) {
      EXPECT_FALSE(e.data.is_discarded());
      if (e.type == "measurement") (e.data["coarse"].get<bool>() ? coarse : final_measurement) = true;
    }
    EXPECT_TRUE(coarse);
    EXPECT_TRUE(final_measurement);
  }
}

}  // namespace
}  // namespace pinhole::test
