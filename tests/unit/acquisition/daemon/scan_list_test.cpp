#include "pinhole/acquisition/daemon/scan_list.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/acquisition/daemon/api_error.hpp"

namespace pinhole::acquisition::daemon {
namespace {

using ::testing::HasSubstr;
using Params = std::multimap<std::string, std::string>;

std::string refusal(const Params& params) {
  try {
    parse_list_query(params);
  } catch (const ApiError& e) {
    EXPECT_EQ(e.status(), 400);
    return e.what();
  }
  return "";
}

TEST(ScanList, NoParametersIsTheFirstPageInSubmissionOrder) {
  const ListQuery q = parse_list_query({});
  EXPECT_FALSE(q.state);
  EXPECT_EQ(q.limit, kDefaultListLimit);
  EXPECT_FALSE(q.after);
  EXPECT_FALSE(q.newest_first);
}

TEST(ScanList, ReadsEveryParameter) {
  const ListQuery q =
      parse_list_query({{"state", "done"}, {"limit", "25"}, {"after", "000042-bead"}, {"order", "desc"}});
  EXPECT_EQ(q.state, JobState::Done);
  EXPECT_EQ(q.limit, 25u);
  EXPECT_EQ(q.after, 42);
  EXPECT_TRUE(q.newest_first);
  EXPECT_EQ(q.next_path("000017-x"), "/api/v1/scans?limit=25&state=done&order=desc&after=000017-x");
  EXPECT_EQ(parse_list_query({{"after", "000007"}}).after, 7);  // a bare sequence number is an id too
  EXPECT_EQ(parse_list_query({{"limit", "1000"}}).limit, 1000u);
  EXPECT_EQ(parse_list_query({}).next_path("000001-a"), "/api/v1/scans?limit=100&after=000001-a");
}

TEST(ScanList, RefusesBadPagingParametersSayingWhy) {
  for (const char* bad : {"0", "-1", "1001", "abc", "", "10x", " 5", "1e3", "99999999999999999999"}) {
    EXPECT_THAT(refusal({{"limit", bad}}), HasSubstr("limit must be an integer from 1 to 1000")) << bad;
  }
  for (const char* bad : {"", "../x", "42", "000001-", "000001-A", "000001/..", "%2F"}) {
    EXPECT_THAT(refusal({{"after", bad}}), HasSubstr("after must be a scan id")) << bad;
  }
  EXPECT_THAT(refusal({{"order", "newest"}}), HasSubstr("order must be asc"));
  EXPECT_THAT(refusal({{"state", "finished"}}), HasSubstr("state must be one of"));
  EXPECT_THAT(refusal({{"offset", "10"}}), HasSubstr("unknown query parameter 'offset'"));
  EXPECT_THAT(refusal({{"limit", "5"}, {"limit", "6"}}), HasSubstr("'limit' is given more than once"));
}

TEST(ScanList, ASummaryLeavesOutMeasurementsCountersAndNotes) {
  ScanStatus s;
  s.id = "000003-bead";
  s.plan_name = "bead";
  s.state = JobState::Done;
  s.notes = {"runs on sim"};
  s.measurements["red"]["final"] = {{"iso", 100}, {"objects", nlohmann::json::array({{{"id", 1}}})}};
  s.counters = nlohmann::json::array({{{"sink", "stack-writer"}}});
  s.stack_file = "bead.ome.tif";
  const nlohmann::json j = summary_json(s);
  EXPECT_FALSE(j.contains("measurements"));
  EXPECT_FALSE(j.contains("counters"));
  EXPECT_FALSE(j.contains("notes"));
  EXPECT_EQ(j["id"], "000003-bead");
  EXPECT_EQ(j["state"], "done");
  EXPECT_EQ(j["files"]["stack"], "bead.ome.tif");
  const ScanStatus kept = summary_of(s);
  EXPECT_TRUE(kept.measurements.empty());
  EXPECT_TRUE(kept.counters.empty());
  EXPECT_TRUE(kept.notes.empty());
  EXPECT_EQ(kept.stack_file, "bead.ome.tif");
  EXPECT_EQ(to_json(kept)["progress"], to_json(s)["progress"]);
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
