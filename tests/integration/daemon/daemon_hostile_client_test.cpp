// pinholed against clients that do not play along: bodies over the limit in
// every transfer encoding, control requests without a body, idle and
// half-sent connections, broken Content-Length, Expect: 100-continue. Each
// gets its answer at once and leaves every other client served.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <thread>

#include "daemon_process.hpp"
#include "raw_http.hpp"

namespace pinhole::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::size_t resident_kib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoul(line.substr(6));
  }
  return 0;
}

std::string chunk(const std::string& data) {
  char size[32];
  std::snprintf(size, sizeof size, "%zx\r\n", data.size());
  return size + data + "\r\n";
}

const std::string kChunkedPost =
    "POST /api/v1/scans HTTP/1.1\r\nHost: t\r\nContent-Type: "
    "application/yaml\r\nTransfer-Encoding: chunked\r\n\r\n";

std::size_t scans_listed(DaemonProcess& daemon) {
  auto client = daemon.client();
  return json_of(client.Get("/api/v1/scans"))["scans"].size();
}

TEST(HostileClients, AChunkedBodyOverTheLimitGets413BeforeItIsRead) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state", {"--max-body-bytes", "65536"});
  const std::size_t rss_before = resident_kib(daemon.pid());
  RawConnection c(daemon.port());
  ASSERT_TRUE(c.send(kChunkedPost));
  const std::string piece = chunk(std::string(64 * 1024, '#'));
  std::size_t sent = 0;
  std::string reply;
  // Up to 100 MiB, as long as the daemon takes it; it should stop taking it after the first 64 KiB.
  while (sent < 100u * 1024 * 1024) {
    if (!c.send(piece)) break;
    sent += piece.size();
    reply += c.receive(0ms);
    if (!reply.empty() || c.peer_closed()) break;
  }
  reply += c.receive_response(5s);
  EXPECT_EQ(RawConnection::status_of(reply), 413) << reply.substr(0, 300);
  EXPECT_THAT(reply, HasSubstr("request body larger than 65536 bytes"));
  EXPECT_LT(reply.size(), 4096u) << "the reply echoes the body";
  EXPECT_LT(sent, 32u * 1024 * 1024) << "the daemon went on reading the body";
  EXPECT_LT(resident_kib(daemon.pid()), rss_before + 32 * 1024) << "the body was held in memory";
  EXPECT_EQ(scans_listed(daemon), 0u);
}

TEST(HostileClients, AChunkedPlanIsLimitedLikeOneWithAContentLength) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");  // the default limit, 1 MiB
  {
    // An 8 MiB plan: a real plan padded with a comment.
    RawConnection c(daemon.port());
    const std::string padded =
        small_plan("padded") + "# " + std::string(8 * 1024 * 1024, 'x') + "\n";
    ASSERT_TRUE(c.send(kChunkedPost));
    for (std::size_t at = 0; at < padded.size(); at += 1 << 20) {
      if (!c.send(chunk(padded.substr(at, 1 << 20)))) break;
    }
    c.send("0\r\n\r\n");
    EXPECT_EQ(RawConnection::status_of(c.receive_response(10s)), 413);
  }
  {
    // A chunked plan within the limit is a plan like any other.
    RawConnection c(daemon.port());
    const std::string plan = small_plan("chunked");
    ASSERT_TRUE(
        c.send(kChunkedPost + chunk(plan.substr(0, 40)) + chunk(plan.substr(40)) + "0\r\n\r\n"));
    const std::string reply = c.receive_response(10s);
    EXPECT_EQ(RawConnection::status_of(reply), 201) << reply;
    EXPECT_THAT(reply, HasSubstr("000001-chunked"));
  }
  EXPECT_EQ(scans_listed(daemon), 1u);
}

TEST(HostileClients, CancelAndPauseWithoutABodyAnswerAtOnce) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  const std::string id = submit(client, small_plan("held", 200));
  follow(daemon.url(), id, [](const ReceivedEvent& e) { return e.type == "slice"; });
  // As docs/api.md writes them: no body, no Content-Length.
  const auto curl_post = [&](const std::string& action) {
    return run_command("curl -sS -m 20 -o /dev/null -w '%{http_code} %{time_total}' -X POST " +
                       daemon.url() + "/api/v1/scans/" + id + "/" + action);
  };
  const CommandResult paused = curl_post("pause");
  ASSERT_EQ(paused.exit_code, 0) << paused.err;
  EXPECT_EQ(paused.out.substr(0, 3), "200") << paused.out;
  EXPECT_LT(std::stod(paused.out.substr(4)), 2.0) << paused.out;
  EXPECT_EQ(json_of(client.Get("/api/v1/scans/" + id))["paused"], true);
  const CommandResult cancelled = curl_post("cancel");
  ASSERT_EQ(cancelled.exit_code, 0) << cancelled.err;
  EXPECT_EQ(cancelled.out.substr(0, 3), "202") << cancelled.out;
  EXPECT_LT(std::stod(cancelled.out.substr(4)), 2.0) << cancelled.out;
  EXPECT_EQ(wait_for_state(client, id, "cancelled")["reason"], "cancelled by request");
}

TEST(HostileClients, IdleFollowersAndHalfSentRequestsDoNotShutOutOtherClients) {
  TempDir dir;
  const auto token = dir.write("token", "sesame\n");
  ::chmod(token.c_str(), 0600);
  DaemonProcess daemon(dir.path() / "state", {"--token-file", token.string()});
  httplib::Client client("127.0.0.1", daemon.port());
  client.set_read_timeout(5);
  client.set_bearer_token_auth("sesame");
  const std::string id = [&] {
    const auto r = client.Post("/api/v1/scans", small_plan("long", 200), "application/yaml");
    if (!r || r->status != 201) throw std::runtime_error("submit refused");
    return json::parse(r->body)["id"].get<std::string>();
  }();
  wait_for_state(client, id, "running");
  ASSERT_EQ(client.Post("/api/v1/scans/" + id + "/pause", "", "application/json")->status, 200);

  // 70 requests stopped half-way through their headers (before any token), and
  // 80 followers of the scan's events that read nothing.
  std::vector<RawConnection> idle;
  for (int i = 0; i < 70; ++i) {
    idle.emplace_back(daemon.port());
    ASSERT_TRUE(idle.back().send("GET /api/v1/health HTTP/1.1\r\nHost: t\r\nX-Half: "));
  }
  for (int i = 0; i < 80; ++i) {
    idle.emplace_back(daemon.port());
    ASSERT_TRUE(idle.back().send("GET /api/v1/scans/" + id +
                                 "/events HTTP/1.1\r\nHost: t\r\n"
                                 "Authorization: Bearer sesame\r\n\r\n"));
  }
  std::this_thread::sleep_for(300ms);
  for (const std::string& path :
       std::vector<std::string>{"/api/v1/health", "/api/v1/scans/" + id, "/api/v1/scans"}) {
    const auto t = Clock::now();
    const auto r = client.Get(path);
    ASSERT_TRUE(r) << path << ": " << httplib::to_string(r.error());
    EXPECT_EQ(r->status, 200) << path;
    EXPECT_LT(ms_since(t), 1000) << path;
  }
  const auto t = Clock::now();
  const auto cancelled = client.Post("/api/v1/scans/" + id + "/cancel", "", "application/json");
  ASSERT_TRUE(cancelled) << httplib::to_string(cancelled.error());
  EXPECT_EQ(cancelled->status, 202);
  EXPECT_LT(ms_since(t), 1000);
}

TEST(HostileClients, AHalfSentRequestIsClosedAtTheHeaderTimeout) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state", {"--header-timeout-s", "1"});
  RawConnection half(daemon.port());
  ASSERT_TRUE(half.send("GET /api/v1/health HTTP/1.1\r\nHost: t\r\n"));
  const auto t = Clock::now();
  // Bytes trickling in do not keep it open: the timeout is for the whole header.
  while (ms_since(t) < 5000 && half.send("X-Drip: 1\r\n") && !half.closed_by_peer_within(200ms)) {
  }
  EXPECT_TRUE(half.peer_closed());
  EXPECT_LT(ms_since(t), 3000);
  EXPECT_EQ(json_of(daemon.client().Get("/api/v1/health"))["status"], "ok");
}

TEST(HostileClients, ConnectionsPastThePerClientLimitGet503AndOthersStayServed) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state", {"--max-connections-per-client", "8"});
  std::vector<RawConnection> held;
  for (int i = 0; i < 8; ++i) held.emplace_back(daemon.port());
  std::this_thread::sleep_for(200ms);
  RawConnection over(daemon.port());
  over.send("GET /api/v1/health HTTP/1.1\r\nHost: t\r\n\r\n");
  const std::string reply = over.receive_response(2s);
  EXPECT_EQ(RawConnection::status_of(reply), 503) << reply;
  EXPECT_THAT(reply, HasSubstr("connections"));
  held.clear();
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(json_of(daemon.client().Get("/api/v1/health"))["status"], "ok");
}

TEST(HostileClients, BrokenContentLengthsAndExpectContinueAreAnsweredAtOnce) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  const std::string post =
      "POST /api/v1/scans HTTP/1.1\r\nHost: t\r\nContent-Type: application/yaml\r\n";
  struct Case {
    std::string headers;
    int status;
  };
  const std::vector<Case> cases{
      {"Content-Length: 5000000000\r\n\r\n", 413},  // over the limit, no body follows
      {"Content-Length: 5000000000\r\nExpect: 100-continue\r\n\r\n",
       413},  // refused instead of 100 Continue
      {"Content-Length: -5\r\n\r\n", 400},
      {"Content-Length: twelve\r\n\r\n", 400},
      {"Content-Length: 12\r\nContent-Length: 13\r\n\r\n", 400},
      {"Transfer-Encoding: gzip\r\n\r\n", 400},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.headers);
    RawConnection conn(daemon.port());
    const auto t = Clock::now();
    ASSERT_TRUE(conn.send(post + c.headers));
    const std::string reply = conn.receive_response(5s);
    EXPECT_LT(ms_since(t), 1000);
    EXPECT_EQ(RawConnection::status_of(reply), c.status) << reply;
    EXPECT_THAT(reply, HasSubstr("\"error\"")) << reply;
    EXPECT_THAT(reply, ::testing::Not(HasSubstr("100 Continue")));
  }
  // Within the limit, Expect: 100-continue gets its 100 and then the answer to the body.
  RawConnection conn(daemon.port());
  const std::string plan = small_plan("expected");
  ASSERT_TRUE(conn.send(post + "Content-Length: " + std::to_string(plan.size()) +
                        "\r\nExpect: 100-continue\r\n\r\n"));
  EXPECT_THAT(conn.receive(2s, 10), HasSubstr("100 Continue"));
  ASSERT_TRUE(conn.send(plan));
  EXPECT_EQ(RawConnection::status_of(conn.receive_response(10s)), 201);
}

TEST(HostileClients, KeptAliveRequestsAnswerInUnderTwoMillisecondsMedian) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  client.set_keep_alive(true);
  std::vector<double> ms;
  for (int i = 0; i < 60; ++i) {
    const auto t = Clock::now();
    const auto r = client.Get(i % 2 ? "/api/v1/health" : "/api/v1/scans");
    ms.push_back(ms_since(t));
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
  }
  std::sort(ms.begin(), ms.end());
  const double median = ms[ms.size() / 2];
  RecordProperty("keep_alive_median_ms", std::to_string(median));
  std::printf("keep-alive: median %.3f ms, max %.3f ms over %zu requests\n", median, ms.back(),
              ms.size());
  EXPECT_LT(median, 2.0);
}

TEST(HostileClients, AHugeSeriesIsRefusedBeforeItsEntriesAreValidated) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state", {"--max-body-bytes", "8388608"});
  std::string series =
      small_plan("huge") + "scans:\n";  // every entry a valid plan: validating them all is slow
  for (int i = 0; i < 50000; ++i) series += "  - {name: s" + std::to_string(i) + "}\n";
  auto client = daemon.client();
  const auto t = Clock::now();
  const auto r = client.Post("/api/v1/scans", series, "application/yaml");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body.substr(0, 300);
  EXPECT_THAT(r->body, HasSubstr("50000 scans"));
  EXPECT_LT(ms_since(t), 3000);
  EXPECT_EQ(scans_listed(daemon), 0u);
}

}  // namespace
}  // namespace pinhole::test
