// `pinhole scan` killed with SIGKILL at many points of a scan, then
// `pinhole recover`: every recovered plane equals, bit for bit, the plane at the
// same grid position of the same scan run to completion (the simulator is
// deterministic), and no plane is reported that was not completely written.
#include <chrono>
#include <cstdio>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "scan_process.hpp"

namespace pinhole::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(KillAnywhere, RecoveredPlanesEqualTheCompletedScanAndNoneIsMadeUp) {
  TempDir dir;
  const auto plan = write_quick_plan(dir.path(), "kill");
  const CommandResult ref = run_command(std::string(PINHOLE_BIN) + " scan " + plan.string() + " -q --out " +
                                        (dir.path() / "ref").string());
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  const auto reference = stack_planes(dir.path() / "ref" / "kill.ome.tif");
  ASSERT_EQ(reference.size(), 38u);
  const std::uintmax_t plane_bytes = 128 * 128;

  int mid_scan = 0, before_first_plane = 0;
  constexpr int kKills = 24;
  for (int k = 0; k < kKills; ++k) {
    SCOPED_TRACE("kill " + std::to_string(k));
    const fs::path out = dir.path() / ("run" + std::to_string(k));
    fs::create_directories(out);
    const fs::path partial = out / "kill.ome.tif.partial";
    // Kill once the file passes a point that moves through the scan and lands at varied offsets within a plane.
    const std::uintmax_t threshold = 1 + (plane_bytes * 37 * k) / kKills + (k * 4099) % plane_bytes;
    const pid_t pid = spawn_quiet({PINHOLE_BIN, "scan", plan.string(), "-q", "--out", out.string()});
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    for (;;) {
      std::error_code ec;
      const auto size = fs::file_size(partial, ec);
      if ((!ec && size >= threshold) || std::chrono::steady_clock::now() > deadline) break;
      if (::waitpid(pid, nullptr, WNOHANG) == pid) break;  // finished before the point: nothing to kill
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);

    if (!fs::exists(out / "kill.report.json")) {
      EXPECT_FALSE(fs::exists(partial)) << "a partial file without the report's placeholder";  // killed at the start
      continue;
    }
    const json before = json::parse(read_text(out / "kill.report.json"), nullptr, false);
    if (!before.is_discarded() && before["scan"]["state"] == "completed") {
      // Killed after the scan finished: its stack is whole.
      EXPECT_EQ(stack_planes(out / "kill.ome.tif"), reference);
      continue;
    }
    const std::uintmax_t partial_bytes = fs::exists(partial) ? fs::file_size(partial) : 0;
    const CommandResult r = run_command(std::string(PINHOLE_BIN) + " recover " + partial.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json report = json::parse(read_text(out / "kill.report.json"));
    EXPECT_EQ(report["scan"]["state"], "interrupted");
    const int planes = report["recovery"]["planes_recovered"];
    if (!fs::exists(out / "kill.ome.tif")) {
      // Killed before its first plane was whole: the report says so, and nothing was made up.
      EXPECT_EQ(planes, 0);
      EXPECT_LT(partial_bytes, plane_bytes + 4096);
      ++before_first_plane;
      continue;
    }
    EXPECT_FALSE(fs::exists(partial));
    const auto recovered = stack_planes(out / "kill.ome.tif");
    ASSERT_GE(recovered.size(), 1u);
    ASSERT_LE(recovered.size(), reference.size());
    for (std::size_t z = 0; z < recovered.size(); ++z) EXPECT_EQ(recovered[z], reference[z]) << "plane " << z;
    EXPECT_EQ(planes, static_cast<int>(recovered.size()));  // one pass in order: all recovered are in the stack
    if (report["recovery"]["was_finished"] == false) ++mid_scan;
  }
  std::printf("pinhole scan killed %d times: %d mid-scan, %d before the first plane\n", kKills, mid_scan,
              before_first_plane);
  EXPECT_GE(mid_scan, kKills / 2) << "too few kills landed in the middle of the scan to mean anything";
}

TEST(KillAnywhere, SigtermStopsTheScanAtASliceBoundaryWithAFinishedStackAndACancelledReport) {
  TempDir dir;
  const auto plan = write_quick_plan(dir.path(), "term");
  const CommandResult ref = run_command(std::string(PINHOLE_BIN) + " scan " + plan.string() + " -q --out " +
                                        (dir.path() / "ref").string());
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  const auto reference = stack_planes(dir.path() / "ref" / "term.ome.tif");
  const fs::path out = dir.path() / "out";
  fs::create_directories(out);
  const pid_t pid = spawn_quiet({PINHOLE_BIN, "scan", plan.string(), "-q", "--out", out.string()});
  std::error_code ec;
  while (fs::file_size(out / "term.ome.tif.partial", ec) < 5 * 16384 || ec) {
    if (::waitpid(pid, nullptr, WNOHANG) == pid) FAIL() << "the scan ended before it could be stopped";
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 1);  // the scan did not complete
  EXPECT_FALSE(fs::exists(out / "term.ome.tif.partial"));
  const json report = json::parse(read_text(out / "term.report.json"));
  EXPECT_EQ(report["scan"]["state"], "cancelled");
  const auto planes = stack_planes(out / "term.ome.tif");
  ASSERT_GE(planes.size(), 5u);
  ASSERT_LT(planes.size(), reference.size());
  EXPECT_EQ(static_cast<int>(planes.size()), report["scan"]["planes_written"].get<int>());
  for (std::size_t z = 0; z < planes.size(); ++z) EXPECT_EQ(planes[z], reference[z]) << z;
}

}  // namespace
}  // namespace pinhole::test
