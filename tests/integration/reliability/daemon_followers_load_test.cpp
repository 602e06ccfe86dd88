// pinholed under load, on loopback: 200 event followers, 20 clients polling
// status and 100 half-open connections while a measured dual-pass scan runs.
// Control requests (health, status, cancel) answer with p99 <= 50 ms, every
// follower gets every event, and the scan's numbers and stack are those of the
// same scan run with nobody watching.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include "daemon_process.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "raw_http.hpp"
#include "sim_fault_profile.hpp"

namespace pinhole::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// Under the sanitizers everything runs a few times slower: the bound on latency
// is for the ordinary build; every other check holds in both.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kLatencyBound = false;
#else
constexpr bool kLatencyBound = true;
#endif

constexpr int kFollowers = 200;
constexpr int kPollers = 20;
constexpr int kHalfOpen = 100;
constexpr int kSlices = 60;
const std::string kToken = "load-test-token";

// The load's threads yield to the one that times the daemon: what is measured is
// how soon the daemon answers, not how soon this process gets to read it.
void run_as_background_load() {
  ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 10);
}

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::vector<std::vector<std::uint8_t>> planes_of(const fs::path& stack) {
  acquisition::StackReader reader(stack);
  std::vector<std::vector<std::uint8_t>> planes;
  for (int c = 0; c < reader.info().size_c; ++c) {
    for (int z = 0; z < reader.info().size_z; ++z) planes.push_back(reader.read_plane(c, z).pixels);
  }
  return planes;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

httplib::Client authed(int port) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(30);
  c.set_keep_alive(true);
  c.set_bearer_token_auth(kToken);
  return c;
}

std::string submit_authed(httplib::Client& c, const std::string& plan) {
  const auto r = c.Post("/api/v1/scans", plan, "application/yaml");
  if (!r || r->status != 201)
    throw std::runtime_error("submit refused: " + (r ? r->body : httplib::to_string(r.error())));
  return json::parse(r->body)["id"];
}

TEST(DaemonUnderLoad,
     FollowersPollersAndHalfOpenConnectionsDelayNoControlRequestAndChangeNoNumber) {
  TempDir dir;
  const auto token = dir.write("token", kToken + "\n");
  ::chmod(token.c_str(), 0600);
  // The simulator paced like the instrument (a frame takes as long as on the
  // real one), so the scan leaves the CPU to the clients as a real scan does.
  const auto profile = write_sim_profile_with_faults(dir.path() / "hardware", "[]", "sim.yaml");
  std::string paced = read_text(profile);
  paced.replace(paced.find("realtime: false"), 15, "realtime: true");
  std::ofstream(profile) << paced;
  fs::copy_file(kSourceDir + "/config/dyes.yaml", dir.path() / "dyes.yaml");
  DaemonProcess daemon(dir.path() / "state",
                       {"--token-file", token.string(), "--header-timeout-s", "120"},
                       profile.string());
  auto client = authed(daemon.port());
  const std::string plan = small_plan("load", kSlices, 2);
  const fs::path scans = dir.path() / "state" / "scans";

  // The same scan with nobody watching.
  const std::string quiet = submit_authed(client, plan);
  wait_for_state(client, quiet, "done");
  const json quiet_report = json_of(client.Get("/api/v1/scans/" + quiet + "/report"));

  // The loaded one, held at its first slice until everyone is there; scans queued behind it are
  // cancelled under load.
  const std::string loaded = submit_authed(client, plan);
  wait_until(client, loaded,
             [](const json& s) { return s["progress"]["frames_done"].get<int>() >= 1; });
  ASSERT_EQ(client.Post("/api/v1/scans/" + loaded + "/pause", "", "application/json")->status, 200);
  std::vector<std::string> queued;
  for (int i = 0; i < 20; ++i)
    queued.push_back(submit_authed(client, small_plan("queued-" + std::to_string(i))));

  std::vector<RawConnection> half_open;
  for (int i = 0; i < kHalfOpen; ++i) {
    half_open.emplace_back(daemon.port());
    half_open.back().send("GET /api/v1/health HTTP/1.1\r\nHost: t\r\n");
  }
  std::vector<std::vector<std::pair<std::string, json>>> followed(kFollowers);
  std::vector<std::thread> followers;
  for (int i = 0; i < kFollowers; ++i) {
    followers.emplace_back([&, i] {
      run_as_background_load();
      acquisition::daemon::DaemonClient c(daemon.url(), kToken);
      c.follow_events(
          "/api/v1/scans/" + loaded + "/events", [&](const std::string& type, const json& data) {
            followed[i].emplace_back(type, data);
            return !(type == "state" && data["state"] != "running" && data["state"] != "queued");
          });
    });
  }
  bool all_following = false;
  for (int tries = 0; tries < 500 && !all_following; ++tries) {
    const auto metrics = client.Get("/api/v1/metrics");
    all_following = metrics && metrics->body.find("pinhole_event_followers " +
                                                  std::to_string(kFollowers) + "\n") != std::string::npos;
    if (!all_following) std::this_thread::sleep_for(20ms);
  }
  EXPECT_TRUE(all_following) << "not every follower got its stream";

  std::atomic<bool> over{false};
  std::atomic<int> polls{0}, poll_errors{0};
  std::vector<std::thread> pollers;
  for (int i = 0; i < kPollers; ++i) {
    pollers.emplace_back([&] {
      run_as_background_load();
      auto c = authed(daemon.port());
      while (!over) {
        const auto r = c.Get("/api/v1/scans/" + loaded);
        (r && r->status == 200 ? polls : poll_errors)++;
        std::this_thread::sleep_for(20ms);  // 50 polls a second each, 1000 from the twenty
      }
    });
  }
  std::mutex latencies_mutex;
  std::vector<double> latencies;
  std::vector<std::string> slowest;  // what took longer than the bound, for the failure message
  std::atomic<int> control_errors{0};
  const auto started = Clock::now();
  const auto timed = [&](const char* what, const std::function<httplib::Result()>& request,
                         std::set<int> expected) {
    const auto t = Clock::now();
    const auto r = request();
    const double ms = ms_since(t);
    std::lock_guard lock(latencies_mutex);
    if (!r || !expected.count(r->status)) {
      ++control_errors;
      slowest.push_back(fmt::format("{} answered {}", what,
                                    r ? std::to_string(r->status) : httplib::to_string(r.error())));
    }
    latencies.push_back(ms);
    if (ms > 50)
      slowest.push_back(fmt::format("{} {:.1f} ms at {:.0f} ms", what, ms, ms_since(started) - ms));
  };
  std::thread control([&] {
    auto c = authed(daemon.port());
    std::size_t next_cancel = 0;
    while (!over) {
      timed("health", [&] { return c.Get("/api/v1/health"); }, {200});
      timed("status", [&] { return c.Get("/api/v1/scans/" + loaded); }, {200});
      if (next_cancel < queued.size()) {
        // 200 for a queued scan; 202 if the loaded scan ended and it started meanwhile.
        timed("cancel",
              [&] {
                return c.Post("/api/v1/scans/" + queued[next_cancel++] + "/cancel", "",
                              "application/json");
              },
              {200, 202});
      }
      std::this_thread::sleep_for(5ms);
    }
  });
  // A fresh, authenticated connection beside the half-open ones.
  for (int i = 0; i < 20; ++i)
    timed("new connection", [&] { return authed(daemon.port()).Get("/api/v1/health"); }, {200});

  const auto t_resume = Clock::now();
  const auto resumed = client.Post("/api/v1/scans/" + loaded + "/resume", "", "application/json");
  EXPECT_TRUE(resumed && resumed->status == 200);  // (EXPECT: the threads must still be joined)
  for (auto& t : followers) t.join();
  const double scan_s = ms_since(t_resume) / 1000;
  over = true;
  for (auto& t : pollers) t.join();
  control.join();

  ASSERT_FALSE(latencies.empty());
  const double p50 = percentile(latencies, 0.50), p99 = percentile(latencies, 0.99);
  std::printf(
      "load: %d followers, %d pollers (%d polls), %d half-open; %zu control requests: p50 %.2f ms, "
      "p99 %.2f ms, max %.2f ms; scan %.1f s under load\n",
      kFollowers, kPollers, polls.load(), kHalfOpen, latencies.size(), p50, p99,
      *std::max_element(latencies.begin(), latencies.end()), scan_s);
  RecordProperty("control_p99_ms", std::to_string(p99));
  if (kLatencyBound) {
    EXPECT_LE(p99, 50.0) << fmt::format("{}", fmt::join(slowest, "; "));
  }
  EXPECT_EQ(control_errors, 0) << fmt::format("{}", fmt::join(slowest, "; "));
  EXPECT_EQ(poll_errors, 0);
  EXPECT_GT(polls, kPollers);

  // Every follower: the state first, each slice once and in order up to the last, the final state.
  const json report = json_of(client.Get("/api/v1/scans/" + loaded + "/report"));
  int complete = 0;
  for (const auto& events : followed) {
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.front().first, "state");
    EXPECT_EQ(events.back().second["state"], "done");
    int frames = events.front().second["progress"]["frames_done"];
    bool final_measurement = false, in_order = true;
    for (const auto& [type, data] : events) {
      if (type == "slice") in_order = in_order && data["frames_done"] == ++frames;
      if (type == "measurement" && !data["coarse"].get<bool>()) final_measurement = true;
    }
    if (in_order && frames == kSlices && final_measurement) ++complete;
  }
  EXPECT_EQ(complete, kFollowers);

  // The numbers and the stack of the unwatched scan, to the bit.
  EXPECT_EQ(report["scan"]["state"], "completed");
  ASSERT_EQ(report["objects"].size(), quiet_report["objects"].size());
  EXPECT_EQ(report["objects"], quiet_report["objects"]);
  for (const auto& c : report["scan"]["counters"]) EXPECT_EQ(c["dropped"], 0) << c.dump();
  EXPECT_EQ(planes_of(scans / loaded / "load.ome.tif"), planes_of(scans / quiet / "load.ome.tif"));
}

}  // namespace
}  // namespace pinhole::test
