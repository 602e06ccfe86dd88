// pinholed under faults: a scan the fault policy aborts ends failed with the
// fault, slice and retries in its report, and the daemon serves the next scan.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_process.hpp"
#include "sim_fault_profile.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

TEST(DaemonFaults, AbortedScanReportsTheFaultAndTheNextScanRuns) {
  TempDir dir;
  // pinholed opens the simulated instrument afresh for every scan, so each scan
  // meets these faults: frame 2 comes back short, moves 5, 6 and 7 stall.
  // As hardware/sim.yaml, so the plans' `hardware: ../hardware/sim.yaml` names this daemon's instrument.
  const auto profile = write_sim_profile_with_faults(
      dir.path() / "hardware",
      "[{kind: wrong_size_frame, at_frame: 2}, {kind: stage_stall, at_move: 5}, {kind: stage_stall, at_move: 6}, "
      "{kind: stage_stall, at_move: 7}]",
      "sim.yaml");
  std::filesystem::create_symlink(kSourceDir + "/config/dyes.yaml", dir.path() / "dyes.yaml");  // plans' ../dyes.yaml
  DaemonProcess daemon(dir.path() / "state", {}, profile.string());
  auto client = daemon.client();
  const std::string first = submit(client, small_plan("first", 20));
  const std::string second = submit(client, small_plan("second", 4));  // four moves: never reaches move 5
  const json failed = wait_until(client, first, [](const json& s) { return s["state"] == "failed"; });
  EXPECT_THAT(failed["reason"].get<std::string>(), HasSubstr("still moving after 30 s"));
  const json report = json_of(client.Get("/api/v1/scans/" + first + "/report"));
  ASSERT_EQ(report["scan"]["faults"].size(), 2u);
  EXPECT_EQ(report["scan"]["faults"][0]["kind"], "wrong_size_frame");
  EXPECT_TRUE(report["scan"]["faults"][0]["recovered"]);
  EXPECT_EQ(report["scan"]["fault"]["kind"], "stage_stall");
  EXPECT_EQ(report["scan"]["fault"]["slice"]["grid_index"], 5);
  EXPECT_EQ(report["scan"]["fault"]["retries"], 2);
  EXPECT_EQ(report["scan"]["frames_acquired"], 5);

  const json done = wait_until(client, second, [](const json& s) { return s["state"] == "done" || s["state"] == "failed"; });
  EXPECT_EQ(done["state"], "done") << done.dump();
  const json next = json_of(client.Get("/api/v1/scans/" + second + "/report"));
  ASSERT_EQ(next["scan"]["faults"].size(), 1u);
  EXPECT_EQ(next["scan"]["faults"][0]["kind"], "wrong_size_frame");
  EXPECT_EQ(next["scan"]["faults"][0]["slice"]["grid_index"], 2);
  EXPECT_EQ(next["scan"]["frames_acquired"], 4);
  const auto health = client.Get("/api/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

TEST(DaemonFaults, RepeatedScansOfOnePlanGiveIdenticalNumbers) {
  // No bleaching or stage state carried from one scan to the next.
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  std::vector<json> objects;
  for (int i = 0; i < 3; ++i) {
    const std::string id = submit(client, small_plan("same", 20));
    wait_for_state(client, id, "done");
    objects.push_back(json_of(client.Get("/api/v1/scans/" + id + "/report"))["objects"]);
  }
  ASSERT_FALSE(objects[0].empty());
  EXPECT_EQ(objects[1], objects[0]);
  EXPECT_EQ(objects[2], objects[0]);
}

}  // namespace
}  // namespace pinhole::test
