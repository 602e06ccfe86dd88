// The daemon's memory stays bounded however many scans it has run: ended scans
// past --history leave memory and the listing but are still answered by id
// from the state dir; GET /scans pages with limit and a cursor.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_process.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

std::vector<std::string> ids_of(const json& page) {
  std::vector<std::string> ids;
  for (const auto& s : page["scans"]) ids.push_back(s["id"]);
  return ids;
}

// Every page of `query`, following `next` to the end.
std::vector<std::string> all_pages(httplib::Client& client, const std::string& query, int* pages = nullptr) {
  std::vector<std::string> ids;
  std::string path = "/api/v1/scans?" + query;
  for (int n = 1;; ++n) {
    const json page = json_of(client.Get(path));
    for (const auto& id : ids_of(page)) ids.push_back(id);
    if (page["next"].is_null()) {
      if (pages) *pages = n;
      return ids;
    }
    path = page["next"];
    if (n > 100) throw std::runtime_error("paging does not end");
  }
}

TEST(DaemonHistory, EndedScansPastTheHistoryAreUnlistedButStillServedById) {
  TempDir dir;
  const auto state = dir.path() / "state";
  std::vector<std::string> ids;
  {
    DaemonProcess daemon(state, {"--history", "2"});
    auto client = daemon.client();
    for (int i = 0; i < 4; ++i) {
      std::string name = "h";  // not "h" + to_string(i): GCC 12 -O3 warns a false -Wrestrict there
      name += std::to_string(i);
      ids.push_back(submit(client, small_plan(name, 10)));
    }
    for (const auto& id : ids) wait_for_state(client, id, "done");

    const json listed = json_of(client.Get("/api/v1/scans"));
    EXPECT_EQ(ids_of(listed), (std::vector<std::string>{ids[2], ids[3]}));  // the newest two
    EXPECT_EQ(listed["total"], 2);
    EXPECT_EQ(listed["evicted"], 2);
    EXPECT_TRUE(listed["next"].is_null());
    // A list shows summaries; the scan itself has the whole status.
    EXPECT_FALSE(listed["scans"][0].contains("measurements"));
    EXPECT_EQ(listed["scans"][0]["files"]["stack"], "h2.ome.tif");

    // The oldest, evicted: its status (in full), report, stack and late event stream, from disk.
    const json first = json_of(client.Get("/api/v1/scans/" + ids[0]));
    EXPECT_EQ(first["state"], "done");
    EXPECT_EQ(first["progress"]["frames_done"], 10);
    EXPECT_TRUE(first["measurements"]["red"].contains("final"));
    EXPECT_FALSE(first["notes"].empty());
    EXPECT_EQ(client.Get("/api/v1/scans/" + ids[0] + "/report")->status, 200);
    EXPECT_EQ(client.Get("/api/v1/scans/" + ids[0] + "/stack")->status, 200);
    const auto events = follow(daemon.url(), ids[0]);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].data["state"], "done");
    EXPECT_TRUE(events[0].data["measurements"]["red"].contains("final"));
    const auto control = client.Post("/api/v1/scans/" + ids[0] + "/cancel", "", "application/json");
    EXPECT_EQ(control->status, 409);  // it ended: the same answer as for a listed ended scan
    EXPECT_THAT(control->body, HasSubstr("ended"));
    // A listed ended scan is read back in full as well.
    EXPECT_TRUE(json_of(client.Get("/api/v1/scans/" + ids[3]))["measurements"]["red"].contains("final"));
    // Frames are only of the latest scan.
    EXPECT_EQ(client.Get("/api/v1/scans/" + ids[3] + "/frames/latest")->status, 200);
    const auto old_frame = client.Get("/api/v1/scans/" + ids[0] + "/frames/latest");
    EXPECT_EQ(old_frame->status, 404);
    EXPECT_THAT(old_frame->body, HasSubstr("latest scan only"));

    const std::string metrics = client.Get("/api/v1/metrics")->body;
    EXPECT_THAT(metrics, HasSubstr("pinhole_scans{state=\"done\"} 4\n"));  // every scan is still counted
    EXPECT_THAT(metrics, HasSubstr("pinhole_scans_in_memory 2\n"));
    EXPECT_THAT(metrics, HasSubstr("pinhole_scans_evicted 2\n"));
    EXPECT_EQ(daemon.stop(SIGTERM), 0);
  }
  // After a restart the same history is kept, and the ids go on.
  DaemonProcess again(state, {"--history", "2"});
  auto client = again.client();
  const json listed = json_of(client.Get("/api/v1/scans"));
  EXPECT_EQ(ids_of(listed), (std::vector<std::string>{ids[2], ids[3]}));
  EXPECT_EQ(listed["evicted"], 2);
  EXPECT_EQ(json_of(client.Get("/api/v1/scans/" + ids[1]))["state"], "done");
  EXPECT_EQ(submit(client, small_plan("next", 10)).substr(0, 6), "000005");
  // A folder removed from the state dir is gone for good: 404, saying so.
  std::filesystem::remove_all(state / "scans" / ids[0]);
  const auto gone = client.Get("/api/v1/scans/" + ids[0]);
  EXPECT_EQ(gone->status, 404);
  EXPECT_THAT(gone->body, HasSubstr("no scan with id"));
  EXPECT_EQ(client.Get("/api/v1/scans/" + ids[0] + "/report")->status, 404);
}

TEST(DaemonHistory, AHistoryOfZeroListsOnlyQueuedAndRunningScans) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state", {"--history", "0"});
  auto client = daemon.client();
  const std::string id = submit(client, small_plan("zero", 10));
  wait_for_state(client, id, "done");
  const json listed = json_of(client.Get("/api/v1/scans"));
  EXPECT_TRUE(listed["scans"].empty());
  EXPECT_EQ(listed["evicted"], 1);
  EXPECT_EQ(json_of(client.Get("/api/v1/scans/" + id))["state"], "done");
  EXPECT_EQ(client.Get("/api/v1/scans/" + id + "/report")->status, 200);
}

TEST(DaemonHistory, TheListPagesWithLimitAndCursorInEitherOrder) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  // One scan held paused at its first slice, five queued behind it.
  std::vector<std::string> ids{submit(client, small_plan("running", 60))};
  follow(daemon.url(), ids[0], [](const ReceivedEvent& e) { return e.type == "slice"; });
  ASSERT_EQ(client.Post("/api/v1/scans/" + ids[0] + "/pause", "", "application/json")->status, 200);
  for (int i = 0; i < 5; ++i) ids.push_back(submit(client, small_plan("queued-" + std::to_string(i), 10)));

  const json first = json_of(client.Get("/api/v1/scans?limit=2"));
  EXPECT_EQ(ids_of(first), (std::vector<std::string>{ids[0], ids[1]}));
  EXPECT_EQ(first["total"], 6);
  EXPECT_EQ(first["next"], "/api/v1/scans?limit=2&after=" + ids[1]);
  int pages = 0;
  EXPECT_EQ(all_pages(client, "limit=2", &pages), ids);
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(all_pages(client, "limit=4", &pages), ids);
  EXPECT_EQ(pages, 2);
  EXPECT_EQ(all_pages(client, "limit=6", &pages), ids);
  EXPECT_EQ(pages, 1);  // an exactly full page is the last one
  EXPECT_EQ(all_pages(client, ""), ids);  // the default limit holds them all
  const std::vector<std::string> newest_first(ids.rbegin(), ids.rend());
  EXPECT_EQ(all_pages(client, "limit=4&order=desc"), newest_first);
  // Filtered by state, with the cursor carried in `next`.
  const json queued = json_of(client.Get("/api/v1/scans?state=queued&limit=3"));
  EXPECT_EQ(queued["total"], 5);
  EXPECT_EQ(queued["next"], "/api/v1/scans?limit=3&state=queued&after=" + ids[3]);
  EXPECT_EQ(all_pages(client, "state=queued&limit=3"), std::vector<std::string>(ids.begin() + 1, ids.end()));
  EXPECT_EQ(ids_of(json_of(client.Get("/api/v1/scans?state=running"))), std::vector<std::string>{ids[0]});
  // The cursor need not be a listed id: it is a position in submission order.
  EXPECT_EQ(ids_of(json_of(client.Get("/api/v1/scans?after=000004"))), (std::vector<std::string>{ids[4], ids[5]}));
  EXPECT_TRUE(json_of(client.Get("/api/v1/scans?after=000099-x"))["scans"].empty());

  // Bad paging parameters: 400, each saying what is wrong.
  const std::vector<std::pair<std::string, std::string>> bad{
      {"limit=0", "limit must be an integer from 1 to 1000"},
      {"limit=1001", "limit must be an integer from 1 to 1000"},
      {"limit=ten", "limit must be an integer from 1 to 1000"},
      {"limit=-3", "limit must be an integer from 1 to 1000"},
      {"limit=2&limit=3", "given more than once"},
      {"after=..%2Fetc", "after must be a scan id"},
      {"after=1", "after must be a scan id"},
      {"order=random", "order must be asc"},
      {"offset=2", "unknown query parameter 'offset'"},
      {"state=finished", "state must be one of"}};
  for (const auto& [query, message] : bad) {
    const auto r = client.Get("/api/v1/scans?" + query);
    ASSERT_TRUE(r) << query;
    EXPECT_EQ(r->status, 400) << query;
    EXPECT_THAT(json::parse(r->body)["error"].get<std::string>(), HasSubstr(message)) << query;
  }

  for (auto it = ids.rbegin(); it != ids.rend(); ++it) client.Post("/api/v1/scans/" + *it + "/cancel", "", "application/json");
  wait_for_state(client, ids[0], "cancelled");
  EXPECT_EQ(json_of(client.Get("/api/v1/scans?state=cancelled"))["total"], 6);
}

}  // namespace
}  // namespace pinhole::test
