// pinholed with the simulator: the example plan through the API gives the same
// numbers and stack as `pinhole scan`; events, previews, devices, metrics, queue order.
#include <future>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_process.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

std::vector<std::vector<std::uint8_t>> planes_of(const std::filesystem::path& stack) {
  acquisition::StackReader reader(stack);
  std::vector<std::vector<std::uint8_t>> planes;
  for (int c = 0; c < reader.info().size_c; ++c) {
    for (int z = 0; z < reader.info().size_z; ++z) planes.push_back(reader.read_plane(c, z).pixels);
  }
  return planes;
}

void expect_same_objects(const json& a, const json& b) {
  ASSERT_EQ(a.size(), b.size()) << a.dump() << "\n" << b.dump();
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (const char* key : {"volume_um3", "enclosed_volume_um3", "area_um2", "sphericity"}) {
      EXPECT_DOUBLE_EQ(a[i][key].get<double>(), b[i][key].get<double>()) << key;
    }
    EXPECT_EQ(a[i]["centroid_um"], b[i]["centroid_um"]);
    EXPECT_EQ(a[i]["voxels"], b[i]["voxels"]);
  }
}

TEST(DaemonApi, TheExamplePlanGivesTheNumbersAndStackOfPinholeScan) {
  TempDir dir;
  const std::string plan = kSourceDir + "/config/scans/bead-single-pass.yaml";
  // The CLI's scan of the same plan, on its own instrument, while the daemon scans.
  auto cli = std::async(std::launch::async, [&] {
    return run_command(std::string(PINHOLE_BIN) + " scan " + plan + " -q --out " + (dir.path() / "cli").string());
  });
  DaemonProcess daemon(dir.path() / "state");
  const CommandResult posted = run_command("curl -sS -X POST -H 'Content-Type: application/yaml' --data-binary @" +
                                           plan + " " + daemon.url() + "/api/v1/scans");
  ASSERT_EQ(posted.exit_code, 0) << posted.err;
  const std::string id = json::parse(posted.out)["id"];
  EXPECT_EQ(id, "000001-bead-single-pass");

  const auto events = follow(daemon.url(), id);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().type, "state");
  EXPECT_EQ(events.back().type, "state");
  EXPECT_EQ(events.back().data["state"], "done");
  int slices = 0;
  int last_frames_done = events.front().data["progress"]["frames_done"];
  json final_objects;
  for (const auto& e : events) {
    if (e.type == "slice") {
      ++slices;
      EXPECT_EQ(e.data["frames_done"], ++last_frames_done) << "a slice event is missing or repeated";
    }
    if (e.type == "measurement" && !e.data["coarse"].get<bool>()) final_objects = e.data["objects"];
  }
  // The scan may have taken its first frames before the follower connected (a loaded
  // machine): those are in the first state's progress, and every later one is an event.
  EXPECT_EQ(events.front().data["progress"]["frames_done"].get<int>() + slices, 70);
  EXPECT_GT(slices, 0);
  ASSERT_FALSE(final_objects.is_null()) << "no final measurement event";

  auto client = daemon.client();
  const auto report_reply = client.Get("/api/v1/scans/" + id + "/report");
  ASSERT_TRUE(report_reply);
  ASSERT_EQ(report_reply->status, 200);
  const json report = json::parse(report_reply->body);
  const auto stack_reply = client.Get("/api/v1/scans/" + id + "/stack");
  ASSERT_TRUE(stack_reply);
  ASSERT_EQ(stack_reply->status, 200);
  EXPECT_EQ(stack_reply->get_header_value("Content-Type"), "image/tiff");
  const auto fetched = dir.write("fetched.ome.tif", stack_reply->body);

  const CommandResult scanned = cli.get();
  ASSERT_EQ(scanned.exit_code, 0) << scanned.err;
  const json cli_report = json::parse(read_text(dir.path() / "cli" / "bead-single-pass.report.json"));
  expect_same_objects(report["objects"], cli_report["objects"]);
  expect_same_objects(final_objects, cli_report["objects"]);
  EXPECT_EQ(report["error_pct"], cli_report["error_pct"]);
  EXPECT_EQ(planes_of(fetched), planes_of(dir.path() / "cli" / "bead-single-pass.ome.tif"));
  ASSERT_TRUE(report["scan"]["counters"].is_array() && !report["scan"]["counters"].empty()) << report.dump();
  for (const auto& c : report["scan"]["counters"]) EXPECT_EQ(c["dropped"], 0) << c.dump();
}

TEST(DaemonApi, ALateFollowerGetsTheCurrentStateFirst) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  const std::string id = submit(client, small_plan("late"));
  wait_for_state(client, id, "done");
  const auto events = follow(daemon.url(), id);
  ASSERT_EQ(events.size(), 1u);  // the scan is over: its state, then the stream ends
  EXPECT_EQ(events[0].type, "state");
  EXPECT_EQ(events[0].data["state"], "done");
  EXPECT_EQ(events[0].data["progress"]["frames_done"], 20);
  EXPECT_TRUE(events[0].data["measurements"]["red"].contains("final"));
}

TEST(DaemonApi, ServesPreviewDevicesHealthMetricsAndFiles) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  const std::string id = submit(client, small_plan("files"));
  wait_for_state(client, id, "done");

  const auto png = client.Get("/api/v1/scans/" + id + "/frames/latest?channel=red");
  ASSERT_TRUE(png);
  EXPECT_EQ(png->status, 200);
  EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(png->body.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(client.Get("/api/v1/scans/" + id + "/frames/latest")->status, 200);  // the first channel
  const auto no_channel = client.Get("/api/v1/scans/" + id + "/frames/latest?channel=blue");
  EXPECT_EQ(no_channel->status, 404);
  EXPECT_THAT(no_channel->body, HasSubstr("channels: red"));

  const json devices = json_of(client.Get("/api/v1/devices"));
  EXPECT_EQ(devices["instrument"], "sim-confocal");
  ASSERT_EQ(devices["devices"].size(), 3u);
  for (const auto& d : devices["devices"]) {
    EXPECT_EQ(d["driver"], "sim");
    EXPECT_EQ(d["state"], "idle");
  }
  EXPECT_EQ(json_of(client.Get("/api/v1/health"))["status"], "ok");

  const auto metrics = client.Get("/api/v1/metrics");
  EXPECT_THAT(metrics->get_header_value("Content-Type"), HasSubstr("text/plain"));
  EXPECT_THAT(metrics->body, HasSubstr("pinhole_frames_acquired_total 20\n"));
  EXPECT_THAT(metrics->body, HasSubstr("pinhole_scans{state=\"done\"} 1\n"));
  EXPECT_THAT(metrics->body, HasSubstr("pinhole_frames_dropped_total 0\n"));
  EXPECT_THAT(metrics->body, HasSubstr("pinhole_queue_depth 0\n"));

  const json scans = json_of(client.Get("/api/v1/scans"));
  ASSERT_EQ(scans["scans"].size(), 1u);
  EXPECT_EQ(scans["scans"][0]["files"]["stack"], "files.ome.tif");
  EXPECT_EQ(json_of(client.Get("/api/v1/scans?state=queued"))["scans"].size(), 0u);
  EXPECT_EQ(json_of(client.Get("/api/v1/scans/" + id + "/report"))["schema"], "pinhole.report/1");
  const auto mesh = client.Get("/api/v1/scans/" + id + "/mesh?object=1");
  EXPECT_EQ(mesh->status, 404);  // the plan did not ask for meshes
  EXPECT_THAT(mesh->body, HasSubstr("measure: mesh: true"));
  EXPECT_EQ(client.Get("/api/v1/scans/" + id + "/mesh?object=x")->status, 400);
}

TEST(DaemonApi, ServesTheObjectMeshAPlanAskedFor) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  std::string plan = small_plan("meshes");
  const std::string measure = "min_object_um3: 10}";
  plan.replace(plan.find(measure), measure.size(), "min_object_um3: 10, mesh: true}");
  const std::string id = submit(client, plan);
  wait_for_state(client, id, "done");
  const json report = json_of(client.Get("/api/v1/scans/" + id + "/report"));
  ASSERT_EQ(report["objects"].size(), 1u);
  EXPECT_EQ(report["meshes"]["red"][1]["file"], "meshes.red.object-1.ply");
  const auto mesh = client.Get("/api/v1/scans/" + id + "/mesh?object=1");
  ASSERT_TRUE(mesh);
  EXPECT_EQ(mesh->status, 200);
  EXPECT_EQ(mesh->get_header_value("Content-Type"), "application/x-ply");
  EXPECT_EQ(mesh->body.substr(0, 4), "ply\n");
  EXPECT_THAT(mesh->body.substr(0, 300), HasSubstr("element face "));
  // Byte for byte the file beside the report.
  EXPECT_EQ(mesh->body, read_text(dir.path() / "state" / "scans" / id / "meshes.red.object-1.ply"));
  EXPECT_EQ(client.Get("/api/v1/scans/" + id + "/mesh?object=2")->status, 404);
}

TEST(DaemonApi, RunsQueuedScansOneAtATimeInSubmissionOrder) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  auto client = daemon.client();
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) ids.push_back(submit(client, small_plan("queue-" + std::to_string(i))));
  EXPECT_EQ(ids[0], "000001-queue-0");
  EXPECT_EQ(ids[2], "000003-queue-2");
  std::vector<json> done;
  for (const auto& id : ids) done.push_back(wait_for_state(client, id, "done"));
  for (int i = 1; i < 3; ++i) {
    EXPECT_GE(done[i]["started_at"].get<std::string>(), done[i - 1]["finished_at"].get<std::string>());
  }
}

}  // namespace
}  // namespace pinhole::test
