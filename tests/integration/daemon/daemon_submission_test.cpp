// A submission becomes a scan or leaves nothing behind: text JSON and OME
// cannot hold is refused at its key with 400 (no folder, no sequence number
// used); every answer is JSON, whatever bytes the path held; a crash while a
// submission is stored leaves nothing the next start would take for a scan.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "daemon_process.hpp"

namespace pinhole::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

std::vector<std::string> folders_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(DaemonSubmission, TextThatIsNotUtf8IsRefusedAtItsKeyAndLeavesNothingBehind) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  std::string plan = small_plan("x");
  plan.replace(plan.find("name: x"), 7, "name: caf\xff");
  const auto r = client.Post("/api/v1/scans", plan, "application/yaml");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
  const json j = json::parse(r->body);  // well-formed JSON, though the plan was not UTF-8
  EXPECT_EQ(j["key"], "name");
  EXPECT_EQ(j["line"], 1);
  EXPECT_THAT(j["error"].get<std::string>(), HasSubstr("must be UTF-8 text"));
  std::string described = small_plan("y") + "description: \"bell \\a\"\n";
  EXPECT_EQ(client.Post("/api/v1/scans", described, "application/yaml")->status, 400);
  EXPECT_TRUE(folders_in(dir.path() / "state" / "scans").empty());
  // The refused submissions used no sequence number.
  EXPECT_EQ(submit(client, small_plan("fine")), "000001-fine");
}

TEST(DaemonSubmission, EveryAnswerIsJsonWhateverBytesThePathHolds) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  for (const char* path :
       {"/api/v1/scans/%ff%fe", "/api/v1/scans/%ff%fe/report", "/api/v1/scans/%c0%af/stack",
        "/api/v1/%ff", "/api/v1/scans?state=%ff", "/api/v1/scans/000001-x/mesh?object=%ff"}) {
    const auto r = client.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_GE(r->status, 400) << path;
    EXPECT_LT(r->status, 500) << path << " " << r->body;
    const json j = json::parse(r->body, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << path << " " << r->body;
    EXPECT_TRUE(j.contains("error")) << path;
  }
  EXPECT_THAT(client.Get("/api/v1/scans/%ff%fe")->body,
              HasSubstr("\\\\xFF\\\\xFE' is not a scan id"));
}

TEST(DaemonSubmission, ACrashWhileASubmissionIsStoredLeavesNoScanBehind) {
  TempDir dir;
  const fs::path state = dir.path() / "state";
  std::string series_ids[3];
  {
    DaemonProcess daemon(state);
    auto client = daemon.client();
    // A long scan held at its first slice keeps the series queued.
    const std::string held = submit(client, small_plan("held", 200));
    follow(daemon.url(), held, [](const ReceivedEvent& e) { return e.type == "slice"; });
    ASSERT_EQ(client.Post("/api/v1/scans/" + held + "/pause", "", "application/json")->status, 200);
    const std::string series =
        "name: trio\nhardware: ../hardware/sim.yaml\n"
        "stack: {start_um: 0.0, step_um: 0.8, slices: 20}\n"
        "detector: {roi: {x: 192, y: 192, width: 128, height: 128}}\n"
        "channels:\n  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500,"
        " pixel_dwell_us: 4.0}\n"
        "scans:\n  - {name: trio-a}\n  - {name: trio-b}\n  - {name: trio-c}\n";
    const auto r = client.Post("/api/v1/scans", series, "application/yaml");
    ASSERT_EQ(r->status, 201) << r->body;
    for (int i = 0; i < 3; ++i) series_ids[i] = json::parse(r->body)["series"]["scans"][i];
    daemon.stop(SIGKILL);
  }
  // What a crash part-way through storing that series would have left: its last
  // member's folder never renamed into place, and a single plan half stored.
  fs::rename(state / "scans" / series_ids[2], state / "scans" / (".incoming-" + series_ids[2]));
  fs::create_directories(state / "scans" / ".incoming-000005-half");
  std::ofstream(state / "scans" / ".incoming-000005-half" / "plan.yaml") << small_plan("half");

  DaemonProcess again(state);
  auto client = again.client();
  const json listed = json_of(client.Get("/api/v1/scans"));
  ASSERT_EQ(listed["scans"].size(), 1u) << listed.dump(1);
  EXPECT_EQ(listed["scans"][0]["id"], "000001-held");
  EXPECT_EQ(folders_in(state / "scans"), std::vector<std::string>{"000001-held"});
  EXPECT_EQ(submit(client, small_plan("after")), "000004-after");  // numbers are never given twice
}

}  // namespace
}  // namespace pinhole::test
