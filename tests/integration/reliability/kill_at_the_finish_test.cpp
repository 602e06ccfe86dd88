// Kills the windows a kill from outside rarely hits, and pinholed anywhere.
//
// `pinhole scan` dies (SIGKILL to itself, PINHOLE_CRASH_AT) at each named
// moment of its start and finish: with the partial file made and empty, after
// the stack's final rename, after the partial's removal, inside the report's
// write. pinholed is killed at planes spread over the scan and at the same
// moments. After each, `pinhole recover` (or pinholed's next start) returns
// every plane that reached the disk, bit for bit as in the same scan run to
// the end, and the report's state says what happened.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <thread>

#include "daemon_process.hpp"
#include "run_command.hpp"
#include "scan_process.hpp"

namespace pinhole::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Planes = std::vector<std::vector<std::uint8_t>>;

const std::vector<std::string> kCrashPoints{"partial-opened", "stack-renamed", "partial-removed",
                                            "report-before-rename"};

Planes reference_planes(const TempDir& dir, const fs::path& plan) {
  const CommandResult ref = run_command(std::string(PINHOLE_BIN) + " scan " + plan.string() +
                                        " -q --out " + (dir.path() / "ref").string());
  if (ref.exit_code != 0) throw std::runtime_error("reference scan failed: " + ref.err);
  return stack_planes(dir.path() / "ref" / (plan.stem().string() + ".ome.tif"));
}

// The stack (if any) against the reference: a prefix of it, bit for bit; its plane count.
int check_stack(const fs::path& stack, const Planes& reference) {
  if (!fs::exists(stack)) return 0;
  const Planes planes = stack_planes(stack);
  EXPECT_LE(planes.size(), reference.size());
  for (std::size_t z = 0; z < planes.size() && z < reference.size(); ++z)
    EXPECT_EQ(planes[z], reference[z]) << z;
  return static_cast<int>(planes.size());
}

TEST(KillAtTheFinish, EveryMomentOfTheStartAndFinishOfPinholeScanIsRecoveredTruly) {
  TempDir dir;
  const auto plan = write_quick_plan(dir.path(), "fin");
  const Planes reference = reference_planes(dir, plan);
  for (const std::string& point : kCrashPoints) {
    SCOPED_TRACE(point);
    const fs::path out = dir.path() / point;
    const CommandResult died = run_command("PINHOLE_CRASH_AT=" + point + " " + PINHOLE_BIN +
                                           " scan " + plan.string() + " -q --out " + out.string());
    ASSERT_EQ(died.exit_code, 128 + SIGKILL) << died.err;
    EXPECT_EQ(json::parse(read_text(out / "fin.report.json"))["scan"]["state"], "running");
    const CommandResult r = run_command(std::string(PINHOLE_BIN) + " recover " +
                                        (out / "fin.ome.tif.partial").string());
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const json report = json::parse(read_text(out / "fin.report.json"));
    EXPECT_EQ(report["scan"]["state"], "interrupted");
    EXPECT_FALSE(fs::exists(out / "fin.ome.tif.partial"));
    EXPECT_FALSE(fs::exists(out / "fin.report.json.tmp") && point != "report-before-rename");
    const int planes = check_stack(out / "fin.ome.tif", reference);
    EXPECT_EQ(report["recovery"]["planes_recovered"], planes);
    if (point == "partial-opened") {
      EXPECT_EQ(planes, 0);
      EXPECT_THAT(r.out, ::testing::HasSubstr("no plane"));
    } else {
      EXPECT_EQ(planes,
                static_cast<int>(reference.size()));  // the stack was whole before the report
      EXPECT_EQ(report["recovery"]["was_finished"], true);
    }
  }
}

// One pinholed, killed once; the next start recovers. Returns the status of the scan then.
json kill_pinholed_once(const fs::path& state, const fs::path& plan, const std::string& crash_point,
                        std::uintmax_t threshold, const Planes& reference, int& planes) {
  if (!crash_point.empty()) ::setenv("PINHOLE_CRASH_AT", crash_point.c_str(), 1);
  std::string id;
  {
    DaemonProcess daemon(state);
    ::unsetenv("PINHOLE_CRASH_AT");
    auto client = daemon.client();
    id = submit(client, read_text(plan));
    const fs::path partial = state / "scans" / id / "fin.ome.tif.partial";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      if (crash_point.empty()) {
        std::error_code ec;
        if (fs::file_size(partial, ec) >= threshold && !ec) break;
      }
      if (daemon.exited()) break;  // died at its crash point (or the scan ended first)
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    daemon.stop(SIGKILL);
  }
  DaemonProcess again(state);
  auto client = again.client();
  const json status = json_of(client.Get("/api/v1/scans/" + id));
  planes = check_stack(state / "scans" / id / "fin.ome.tif", reference);
  again.stop(SIGTERM);
  return status;
}

TEST(KillAtTheFinish, PinholedKilledAnywhereRecoversEveryPlaneAtItsNextStart) {
  TempDir dir;
  // Absolute paths inside the config root, as pinholed takes them.
  const auto plan = write_quick_plan(dir.path(), "fin");
  const Planes reference = reference_planes(dir, plan);
  const std::uintmax_t plane_bytes = 128 * 128;
  int killed = 0, mid_scan = 0;
  constexpr int kThresholds = 8;
  for (int k = 0; k < kThresholds + static_cast<int>(kCrashPoints.size()); ++k) {
    const bool at_point = k >= kThresholds;
    const std::string point =
        at_point ? kCrashPoints[static_cast<std::size_t>(k - kThresholds)] : "";
    const std::uintmax_t threshold =
        1 + (plane_bytes * 37 * k) / kThresholds + (k * 4099) % plane_bytes;
    SCOPED_TRACE(at_point ? point : "partial at " + std::to_string(threshold) + " bytes");
    int planes = 0;
    const json s = kill_pinholed_once(dir.path() / ("state" + std::to_string(k)), plan, point,
                                      threshold, reference, planes);
    ++killed;
    if (s["state"] == "done") {  // the scan ended before the kill
      EXPECT_EQ(planes, static_cast<int>(reference.size()));
      continue;
    }
    EXPECT_EQ(s["state"], "failed") << s.dump();
    EXPECT_THAT(s["reason"].get<std::string>(), ::testing::HasSubstr("crash or kill"));
    EXPECT_EQ(s["files"]["partial_stack"], "");
    EXPECT_EQ(s["files"]["partial_planes"], planes) << s.dump();
    const fs::path dir_of_scan =
        dir.path() / ("state" + std::to_string(k)) / "scans" / s["id"].get<std::string>();
    const json report = json::parse(read_text(dir_of_scan / "fin.report.json"));
    EXPECT_EQ(report["scan"]["state"], "interrupted") << report.dump();
    EXPECT_EQ(report["recovery"]["planes_recovered"], planes);
    if (point == "partial-opened")
      EXPECT_EQ(planes, 0);
    else if (at_point)
      EXPECT_EQ(planes, static_cast<int>(reference.size()));
    else if (planes > 0 && planes < static_cast<int>(reference.size()))
      ++mid_scan;
  }
  std::printf(
      "pinholed killed %d times (%zu at named moments of the start and finish), %d mid-scan\n",
      killed, kCrashPoints.size(), mid_scan);
  EXPECT_GE(mid_scan, kThresholds / 2);
}

}  // namespace
}  // namespace pinhole::test
