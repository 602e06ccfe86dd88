// Pause, resume and cancel at slice boundaries; SIGTERM; kill -9 and restart.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_process.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

const std::string kLongPlan = small_plan("long", 60);

// Submits the long plan and pauses it as soon as its first slice is announced,
// so every test below acts on a scan that is certainly in the middle.
std::string submit_and_pause(DaemonProcess& daemon, httplib::Client& client) {
  const std::string id = submit(client, kLongPlan);
  follow(daemon.url(), id, [](const ReceivedEvent& e) { return e.type == "slice"; });
  const auto paused = client.Post("/api/v1/scans/" + id + "/pause", "", "application/json");
  if (!paused || paused->status != 200) throw std::runtime_error("pause refused");
  return id;
}

TEST(DaemonLifecycle, PauseHoldsTheScanAndResumeFinishesIt) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  const std::string id = submit_and_pause(daemon, client);
  const json held = wait_until(client, id, [](const json& s) { return s["paused"] == true; });
  EXPECT_EQ(held["state"], "running");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the slice in flight land
  const int frames = json_of(client.Get("/api/v1/scans/" + id))["progress"]["frames_done"];
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(json_of(client.Get("/api/v1/scans/" + id))["progress"]["frames_done"], frames);
  EXPECT_LT(frames, 60);
  EXPECT_EQ(client.Post("/api/v1/scans/" + id + "/resume", "", "application/json")->status, 200);
  const json done = wait_for_state(client, id, "done");
  EXPECT_EQ(done["progress"]["frames_done"], 60);
  EXPECT_EQ(done["paused"], false);
}

TEST(DaemonLifecycle, CancelStopsARunningScanAndAQueuedOneAtOnce) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  const std::string running = submit_and_pause(daemon, client);
  const std::string queued = submit(client, small_plan("next"));
  const auto queued_cancel = client.Post("/api/v1/scans/" + queued + "/cancel", "", "application/json");
  EXPECT_EQ(queued_cancel->status, 200);
  EXPECT_EQ(json::parse(queued_cancel->body)["state"], "cancelled");
  const auto running_cancel = client.Post("/api/v1/scans/" + running + "/cancel", "", "application/json");
  EXPECT_EQ(running_cancel->status, 202);  // stops at the next slice boundary
  const json cancelled = wait_for_state(client, running, "cancelled");
  EXPECT_EQ(cancelled["reason"], "cancelled by request");
  EXPECT_LT(cancelled["progress"]["frames_done"].get<int>(), 60);
  const json report = json_of(client.Get("/api/v1/scans/" + running + "/report"));
  EXPECT_EQ(report["scan"]["state"], "cancelled");
  EXPECT_EQ(client.Get("/api/v1/scans/" + running + "/stack")->status, 200);
  EXPECT_EQ(json_of(client.Get("/api/v1/scans/" + queued))["state"], "cancelled");
}

TEST(DaemonLifecycle, SigtermStopsAtASliceBoundaryExitsZeroAndKeepsTheQueue) {
  TempDir dir;
  const auto state = dir.path() / "state";
  std::string running, queued;
  {
    DaemonProcess daemon(state);
    auto client = daemon.client();
    running = submit_and_pause(daemon, client);
    queued = submit(client, small_plan("after-restart"));
    EXPECT_EQ(daemon.stop(SIGTERM), 0) << daemon.log();
  }
  DaemonProcess again(state);
  auto client = again.client();
  const json stopped = json_of(client.Get("/api/v1/scans/" + running));
  EXPECT_EQ(stopped["state"], "cancelled");
  EXPECT_THAT(stopped["reason"].get<std::string>(), HasSubstr("asked to stop"));
  EXPECT_EQ(stopped["files"]["stack"], "long.ome.tif");  // closed properly, not left partial
  EXPECT_EQ(stopped["files"]["partial_stack"], "");
  EXPECT_EQ(wait_for_state(client, queued, "done")["progress"]["frames_done"], 20);
}

TEST(DaemonLifecycle, AfterKill9TheInterruptedScanIsFailedAndItsStackRecovered) {
  TempDir dir;
  const auto state = dir.path() / "state";
  std::string id;
  int frames_before_kill = 0;
  {
    DaemonProcess daemon(state);
    auto client = daemon.client();
    id = submit_and_pause(daemon, client);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the writer drains its queue
    frames_before_kill = json_of(client.Get("/api/v1/scans/" + id))["progress"]["frames_done"];
    EXPECT_EQ(daemon.stop(SIGKILL), 128 + SIGKILL);
  }
  DaemonProcess again(state);
  auto client = again.client();
  const json failed = json_of(client.Get("/api/v1/scans/" + id));
  EXPECT_EQ(failed["state"], "failed");
  EXPECT_THAT(failed["reason"].get<std::string>(), HasSubstr("crash or kill"));
  // Recovered at start, as `pinhole recover` would: the partial file became the scan's stack.
  EXPECT_EQ(failed["files"]["stack"], "long.ome.tif");
  EXPECT_EQ(failed["files"]["partial_planes"], frames_before_kill);
  EXPECT_GE(frames_before_kill, 1);
  const json listed = json_of(client.Get("/api/v1/scans?state=failed"));
  ASSERT_EQ(listed["scans"].size(), 1u);
  const json report = json_of(client.Get("/api/v1/scans/" + id + "/report"));
  EXPECT_EQ(report["scan"]["state"], "interrupted");
  EXPECT_EQ(report["recovery"]["planes_recovered"], frames_before_kill);

  const auto stack = client.Get("/api/v1/scans/" + id + "/stack");
  ASSERT_EQ(stack->status, 200);
  const auto saved = dir.write("recovered.ome.tif", stack->body);
  acquisition::StackReader reader(saved);
  EXPECT_EQ(reader.info().kind, acquisition::StackKind::Ome);
  EXPECT_TRUE(reader.info().marked_incomplete);
  EXPECT_EQ(reader.info().size_z * reader.info().size_c, frames_before_kill);
  EXPECT_EQ(reader.info().size_x, 128u);
  const auto plane = reader.read_plane(0, 0);
  EXPECT_EQ(plane.pixels.size(), 128u * 128u);
  // The daemon carries on: the next id follows the old ones.
  EXPECT_EQ(submit(client, small_plan("next")), "000002-next");
}

}  // namespace
}  // namespace pinhole::test
