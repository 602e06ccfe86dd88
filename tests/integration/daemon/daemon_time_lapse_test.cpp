// A time-lapse submitted to pinholed: an event per point carrying every
// track's numbers, and the report `pinhole scan` writes for the same plan,
// number for number.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../time_lapse/time_lapse_plan.hpp"
#include "daemon_process.hpp"
#include "run_command.hpp"
#include "temp_file.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;

// Each track's numbers at each point, as both reports give them.
json track_numbers(const json& report) {
  json out = json::array();
  for (const json& track : report["tracks"]) {
    for (const json& p : track["points"]) {
      out.push_back({track["id"], p["point"], p["state"], p.value("volume_um3", json()),
                     p.value("area_um2", json()), p.value("sphericity", json()),
                     p.value("centroid_um", json())});
    }
  }
  return out;
}

TEST(DaemonTimeLapse, EveryPointIsAnEventAndTheNumbersAreThoseOfPinholeScan) {
  TempDir dir;
  const auto plan = write_time_lapse_plan(dir.path(), "tl", 2);
  const CommandResult cli = run_command(std::string(PINHOLE_BIN) + " scan -q " + plan.string() +
                                        " --out " + (dir.path() / "cli").string());
  ASSERT_EQ(cli.exit_code, 0) << cli.out << cli.err;
  const json cli_report = json::parse(read_text(dir.path() / "cli" / "tl.report.json"));

  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  const std::string id = submit(client, read_text(plan));
  const auto events = follow(daemon.url(), id);
  std::vector<json> points;
  for (const ReceivedEvent& e : events) {
    if (e.type == "time_point") points.push_back(e.data);
  }
  ASSERT_EQ(points.size(), 2u);
  for (int p = 0; p < 2; ++p) {
    EXPECT_EQ(points[p]["point"], p + 1);
    ASSERT_EQ(points[p]["tracks"].size(), 1u);
    EXPECT_EQ(points[p]["tracks"][0]["volume_um3"],
              cli_report["points"][p]["tracks"][0]["volume_um3"]);
  }
  const json status = wait_for_state(client, id, "done");
  EXPECT_EQ(status["files"]["report"], "tl.report.json");
  const json report = json_of(client.Get("/api/v1/scans/" + id + "/report"));
  EXPECT_EQ(report["schema"], "pinhole.time-lapse/1");
  EXPECT_EQ(track_numbers(report), track_numbers(cli_report));
}

}  // namespace
}  // namespace pinhole::test
