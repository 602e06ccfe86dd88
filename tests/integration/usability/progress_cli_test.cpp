// Scan progress on the terminal: while an auto iso waits for its level the
// live volume says so instead of reading 0.0, in `pinhole scan` and in
// `pinhole watch` / `submit --wait` of the daemon's scans.
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "daemon_process.hpp"
#include "quick_plan.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

TEST(ProgressCli, TheLiveVolumeSaysItWaitsForTheLevelRatherThanZero) {
  TempDir dir;  // a single pass with iso: auto: the level comes with the last slice
  const auto r = pinhole("scan " + quote(QuickPlan{}.write(dir)) + " --out " + quote(dir.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("live volume waiting for the level"));
  EXPECT_THAT(r.err, Not(HasSubstr("live volume 0.0")));
}

TEST(ProgressCli, WatchingTheDaemonsScanSaysItWaitsForTheLevel) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  const fs::path plan = QuickPlan{}.write(dir);
  const auto r = pinhole("submit --wait --daemon " + daemon.url() + " " + quote(plan));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("live volume waiting for the level"));
  EXPECT_THAT(r.err, Not(HasSubstr("live volume 0.0")));
}

}  // namespace
}  // namespace pinhole::test
