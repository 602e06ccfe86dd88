// A plan file with a `scans:` list submitted to pinholed: one POST queues every
// entry as its own scan (own id, stack, report) in order; the numbers equal
// those of `pinhole scan` of the same file; a cancel stops the series, a
// restart keeps it queued; a bad entry or a series the queue cannot hold
// queues nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_process.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

// A series of small scans of the bead: shared keys, each entry changing the gain
// (and the first, when `first_slices` is set, its length). Absolute paths, so
// `pinhole scan` reads the same file from anywhere.
std::string series_plan(const std::string& name, const std::vector<int>& gains, int first_slices = 0) {
  std::string text = "name: " + name + "\nhardware: " + kSimProfile + "\ndyes: " + kSourceDir + "/config/dyes.yaml\n" +
                     "stack: {start_um: 0.0, step_um: 0.8, slices: 20}\n"
                     "detector: {roi: {x: 192, y: 192, width: 128, height: 128}}\n"
                     "channels:\n"
                     "  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8, pixel_dwell_us: 4.0,\n"
                     "     measure: {iso: auto, min_object_um3: 10}}\n"
                     "scans:\n";
  for (std::size_t i = 0; i < gains.size(); ++i) {
    text += "  - name: " + name + "-" + std::to_string(gains[i]) + "\n";
    text += "    channels: [{name: red, gain: " + std::to_string(gains[i]) + "}]\n";
    if (i == 0 && first_slices) text += "    stack: {step_um: 0.25, slices: " + std::to_string(first_slices) + "}\n";
  }
  return text;
}

json post_series(httplib::Client& client, const std::string& text, int expected = 201) {
  const auto r = client.Post("/api/v1/scans", text, "application/yaml");
  if (!r) throw std::runtime_error("no answer");
  EXPECT_EQ(r->status, expected) << r->body;
  json body = json::parse(r->body);
  if (expected == 201) {
    EXPECT_EQ(r->get_header_value("Location"), "/api/v1/scans/" + body["scans"][0]["id"].get<std::string>());
  }
  return body;
}

std::vector<std::string> ids_in(const json& submitted) { return submitted["series"]["scans"]; }

TEST(DaemonSeries, OneSubmissionQueuesEveryScanInOrderWithTheNumbersOfPinholeScan) {
  TempDir dir;
  const std::string text = series_plan("gains", {450, 500, 550});
  const auto file = dir.write("gains.yaml", text);
  const CommandResult cli =
      run_command(std::string(PINHOLE_BIN) + " scan -q " + file.string() + " --out " + (dir.path() / "cli").string());
  ASSERT_EQ(cli.exit_code, 0) << cli.err;

  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  const json submitted = post_series(client, text);
  EXPECT_EQ(submitted["series"]["name"], "gains");
  EXPECT_EQ(submitted["series"]["count"], 3);
  const std::vector<std::string> ids = ids_in(submitted);
  EXPECT_EQ(ids, (std::vector<std::string>{"000001-gains-450", "000002-gains-500", "000003-gains-550"}));
  ASSERT_EQ(submitted["scans"].size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const json& s = submitted["scans"][i];
    EXPECT_EQ(s["state"], "queued");
    EXPECT_EQ(s["series"]["name"], "gains");
    EXPECT_EQ(s["series"]["index"], i);
    EXPECT_EQ(s["series"]["count"], 3);
    EXPECT_EQ(s["series"]["scans"], json(ids));
  }
  std::vector<json> done;
  for (const auto& id : ids) done.push_back(wait_for_state(client, id, "done"));
  for (int i = 1; i < 3; ++i) {
    EXPECT_GE(done[i]["started_at"].get<std::string>(), done[i - 1]["finished_at"].get<std::string>());
  }
  for (int i = 0; i < 3; ++i) {
    const std::string name = done[i]["plan"];
    EXPECT_EQ(done[i]["files"]["stack"], name + ".ome.tif");
    EXPECT_EQ(done[i]["series"]["index"], i);  // from status.json, once ended
    const json report = json_of(client.Get("/api/v1/scans/" + ids[i] + "/report"));
    const json from_cli = json::parse(read_text(dir.path() / "cli" / (name + ".report.json")));
    ASSERT_EQ(report["objects"].size(), from_cli["objects"].size()) << name;
    for (std::size_t k = 0; k < report["objects"].size(); ++k) {
      for (const char* key : {"volume_um3", "enclosed_volume_um3", "area_um2"}) {
        EXPECT_DOUBLE_EQ(report["objects"][k][key].get<double>(), from_cli["objects"][k][key].get<double>())
            << name << " " << key;
      }
    }
    EXPECT_EQ(report["settings"]["iso"], from_cli["settings"]["iso"]) << name;
  }
  // The gains differ, so the scans do: the series did not run one entry three times.
  EXPECT_NE(json_of(client.Get("/api/v1/scans/" + ids[0] + "/report"))["settings"]["iso"],
            json_of(client.Get("/api/v1/scans/" + ids[2] + "/report"))["settings"]["iso"]);
  // A plan on its own is still answered as before, without a series.
  const json single = json::parse(client.Post("/api/v1/scans", small_plan("alone", 10), "application/yaml")->body);
  EXPECT_EQ(single["id"], "000004-alone");
  EXPECT_TRUE(single["series"].is_null());
}

// The CLI clients: `pinhole submit` prints one id per entry and, with --wait,
// follows them all; `pinhole status` follows the list's pages to the end.
TEST(DaemonSeries, PinholeSubmitPrintsEveryIdAndStatusListsEveryPage) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  const std::string at = " --daemon " + daemon.url();
  const auto plan = dir.write("cli.yaml", series_plan("cli", {450, 500, 550}));
  const CommandResult submitted =
      run_command(std::string(PINHOLE_BIN) + " submit --wait -q" + at + " " + plan.string());
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  // Every id first, then each scan's end with its results, in order.
  EXPECT_EQ(submitted.out.rfind("000001-cli-450\n000002-cli-500\n000003-cli-550\nscan 000001-cli-450: done\n", 0), 0u)
      << submitted.out;
  const std::size_t second = submitted.out.find("scan 000002-cli-500: done\n");
  EXPECT_LT(submitted.out.find("cli-450.ome.tif"), second);
  EXPECT_LT(second, submitted.out.find("scan 000003-cli-550: done\n"));
  auto client = daemon.client();
  for (const char* id : {"000001-cli-450", "000002-cli-500", "000003-cli-550"}) {
    EXPECT_EQ(json_of(client.Get(std::string("/api/v1/scans/") + id))["state"], "done") << id;
  }
  // Two scans per page: three pages for three scans... and one more, alone.
  run_command(std::string(PINHOLE_BIN) + " submit --wait -q" + at + " " +
              dir.write("alone.yaml", small_plan("alone", 10)).string());
  const CommandResult status = run_command(std::string(PINHOLE_BIN) + " status --json --page-size 2" + at);
  ASSERT_EQ(status.exit_code, 0) << status.err;
  const json listed = json::parse(status.out);
  ASSERT_EQ(listed["scans"].size(), 4u) << status.out;
  EXPECT_EQ(listed["total"], 4);
  std::vector<std::string> ids;
  for (const json& s : listed["scans"]) ids.push_back(s["id"]);
  EXPECT_EQ(ids, (std::vector<std::string>{"000001-cli-450", "000002-cli-500", "000003-cli-550", "000004-alone"}));
  const CommandResult table = run_command(std::string(PINHOLE_BIN) + " status --page-size 1" + at);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_THAT(table.out, HasSubstr("000004-alone"));
  EXPECT_THAT(table.out, HasSubstr("000001-cli-450"));
}

TEST(DaemonSeries, CancellingAScanOfASeriesCancelsTheScansThatHaveNotStarted) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  const std::vector<std::string> ids = ids_in(post_series(client, series_plan("stop", {450, 500, 550}, 60)));
  follow(daemon.url(), ids[0], [](const ReceivedEvent& e) { return e.type == "slice"; });
  const std::string after = submit(client, small_plan("after", 10));  // not of the series: still runs
  ASSERT_EQ(client.Post("/api/v1/scans/" + ids[0] + "/cancel", "", "application/json")->status, 202);
  wait_for_state(client, ids[0], "cancelled");
  for (int i = 1; i < 3; ++i) {
    const json s = wait_for_state(client, ids[i], "cancelled");
    EXPECT_EQ(s["reason"], "cancelled with the rest of series stop: scan " + ids[0] + " was cancelled");
    EXPECT_EQ(s["progress"]["frames_done"], 0);
  }
  wait_for_state(client, after, "done");
}

TEST(DaemonSeries, AFailedScanDoesNotStopItsSeries) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  // The middle entry's stack, 90 um above the focus, leaves the stage's travel from where the stage
  // stands (its home, 0 um): submission cannot know that, the engine's plan check fails it when its
  // turn comes.
  std::string text = series_plan("fail", {450, 500, 550});
  const std::string middle = "  - name: fail-500\n";
  text.insert(text.find(middle) + middle.size(), "    stack: {relative_to: focus, start_um: 90.0}\n");
  const auto r = client.Post("/api/v1/scans", text, "application/yaml");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const std::vector<std::string> ids = json::parse(r->body)["series"]["scans"];
  wait_for_state(client, ids[0], "done");
  const json failed = wait_until(client, ids[1], [](const json& s) { return s["state"] != "queued" && s["state"] != "running"; });
  EXPECT_EQ(failed["state"], "failed");
  EXPECT_THAT(failed["reason"].get<std::string>(), HasSubstr("outside the travel"));
  wait_for_state(client, ids[2], "done");
}

TEST(DaemonSeries, AQueuedSeriesRunsAfterARestartWithItsPlaceInTheSeries) {
  TempDir dir;
  const auto state = dir.path() / "state";
  std::vector<std::string> ids;
  {
    DaemonProcess daemon(state);
    auto client = daemon.client();
    const std::string blocker = submit(client, small_plan("blocker", 60));
    follow(daemon.url(), blocker, [](const ReceivedEvent& e) { return e.type == "slice"; });
    ASSERT_EQ(client.Post("/api/v1/scans/" + blocker + "/pause", "", "application/json")->status, 200);
    ids = ids_in(post_series(client, series_plan("later", {450, 550})));
    EXPECT_EQ(daemon.stop(SIGTERM), 0) << daemon.log();
  }
  DaemonProcess again(state);
  auto client = again.client();
  for (int i = 0; i < 2; ++i) {
    const json s = wait_for_state(client, ids[i], "done");
    EXPECT_EQ(s["series"]["index"], i);
    EXPECT_EQ(s["series"]["scans"], json(ids));
    EXPECT_EQ(s["files"]["stack"], s["plan"].get<std::string>() + ".ome.tif");
  }
  const json high = json_of(client.Get("/api/v1/scans/" + ids[1] + "/report"));
  EXPECT_EQ(high["scan"]["name"], "later-550");
}

TEST(DaemonSeries, ABadEntryOrASeriesTooLongForTheQueueQueuesNothing) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  std::string bad = series_plan("bad", {450, 500});
  bad.replace(bad.find("gain: 500}"), 10, "gain: loud}");
  const json refused = post_series(client, bad, 400);
  EXPECT_THAT(refused["error"].get<std::string>(), HasSubstr("scans[1].channels[0].gain"));
  EXPECT_EQ(refused["source"], "request body");

  std::vector<int> many;
  for (int g = 400; g < 400 + 65; ++g) many.push_back(g);
  const json full = post_series(client, series_plan("many", many), 503);
  EXPECT_THAT(full["error"].get<std::string>(), HasSubstr("the series has 65 scans"));
  EXPECT_THAT(full["error"].get<std::string>(), HasSubstr("nothing was queued"));

  const json listed = json_of(client.Get("/api/v1/scans"));
  EXPECT_EQ(listed["total"], 0);
  EXPECT_EQ(submit(client, small_plan("first", 10)), "000001-first");  // no id was used up
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "state" / "scans" / "000002-many-401"));
}

}  // namespace
}  // namespace pinhole::test
