#include "pinhole/acquisition/daemon/state_store.hpp"

#include <filesystem>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "temp_file.hpp"

namespace pinhole::acquisition::daemon {
namespace {

ScanStatus sample(const std::string& id, JobState state) {
  ScanStatus s;
  s.id = id;
  s.plan_name = "bead";
  s.channels = {"red", "green"};
  s.state = state;
  s.frames_planned = 140;
  s.frames_done = 17;
  s.reason = "why";
  s.measurements["red"]["final"] = {{"iso", 100}};
  s.partial_stack_file = "bead.ome.tif.partial";
  s.partial_planes = 12;
  return s;
}

TEST(StateStore, KeepsPlansAndStatusAcrossInstances) {
  test::TempDir dir;
  {
    StateStore store(dir.path() / "state");
    store.create_scan(sample("000002-bead", JobState::Queued), "name: bead\n");
    store.create_scan(sample("000001-bead", JobState::Running), "name: first\n");
    ScanStatus s = sample("000002-bead", JobState::Queued);
    s.notes = {"a note"};
    store.save_status(s);
  }
  StateStore again(dir.path() / "state");
  const auto scans = again.load_all();
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].status.id, "000001-bead");  // submission order
  EXPECT_EQ(scans[0].status.state, JobState::Running);
  EXPECT_EQ(scans[0].plan_text, "name: first\n");
  EXPECT_EQ(scans[1].status.notes, std::vector<std::string>{"a note"});
  EXPECT_EQ(scans[1].status.channels, (std::vector<std::string>{"red", "green"}));
  EXPECT_EQ(scans[1].status.frames_done, 17);
  EXPECT_EQ(scans[1].status.partial_planes, 12);
  EXPECT_EQ(scans[1].status.measurements["red"]["final"]["iso"], 100);
  EXPECT_TRUE(scans[1].problem.empty());
  EXPECT_FALSE(std::filesystem::exists(again.scan_dir("000002-bead") / "status.json.tmp"));
}

TEST(StateStore, ReportsADamagedStatusFileAndSkipsForeignFolders) {
  test::TempDir dir;
  StateStore store(dir.path());
  store.create_scan(sample("000001-bead", JobState::Done), "name: bead\n");
  dir.write("scans/000001-bead/status.json", "{ not json");
  dir.write("scans/not-a-scan/status.json", "{}");
  dir.write("scans/000003-x/plan.yaml", "name: x\n");  // no status.json
  const auto scans = store.load_all();
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_THAT(scans[0].problem, ::testing::HasSubstr("status.json"));
  EXPECT_EQ(scans[0].status.id, "000001-bead");
  EXPECT_FALSE(scans[1].problem.empty());
}

TEST(StateStore, ReadsOneScanBackByIdForTheScansPastTheHistory) {
  test::TempDir dir;
  StateStore store(dir.path());
  store.create_scan(sample("000001-bead", JobState::Done), "name: bead\n");
  EXPECT_TRUE(store.has_scan("000001-bead"));
  EXPECT_FALSE(store.has_scan("000002-bead"));
  const ScanStatus s = store.read_status("000001-bead");
  EXPECT_EQ(s.state, JobState::Done);
  EXPECT_EQ(s.measurements["red"]["final"]["iso"], 100);
  EXPECT_THROW(store.read_status("000002-bead"), std::runtime_error);
  EXPECT_THROW(store.has_scan("../x"), std::invalid_argument);
  dir.write("scans/000001-bead/status.json", "{ not json");
  EXPECT_THROW(store.read_status("000001-bead"), std::exception);
  std::vector<std::string> visited;
  store.for_each_scan([&](StoredScan&& stored) { visited.push_back(stored.status.id + ":" + (stored.problem.empty() ? "ok" : "damaged")); });
  EXPECT_EQ(visited, std::vector<std::string>{"000001-bead:damaged"});
}

TEST(StateStore, NeverFormsAPathFromAnInvalidId) {
  test::TempDir dir;
  StateStore store(dir.path());
  for (const char* bad : {"..", "../x", "000001/../../etc", ""}) {
    EXPECT_THROW(store.scan_dir(bad), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
