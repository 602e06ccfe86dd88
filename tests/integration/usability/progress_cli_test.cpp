// Scan progress on the terminal: a redrawn bar (elapsed, ETA, slice, pass,
// channel, live volume) when stderr is a terminal, tested under a
// pseudo-terminal, and labelled plain lines otherwise; while an auto iso waits
// for its level the live volume says so instead of reading 0.0, in `pinhole
// scan` and in `pinhole watch` / `submit --wait` of the daemon's scans.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "daemon_process.hpp"
#include "quick_plan.hpp"

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

// `command` with stdin, stdout and stderr on a pseudo-terminal: everything it wrote.
std::string run_in_pty(const std::string& command) {
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (pid < 0) return "forkpty failed";
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::string out;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(master, buffer, sizeof buffer);
    if (n <= 0) break;  // EIO once the child has closed its side
    out.append(buffer, static_cast<std::size_t>(n));
  }
  ::waitpid(pid, nullptr, 0);
  ::close(master);
  return out;
}

TEST(ProgressCli, ATerminalGetsARedrawnBarWithElapsedEtaSlicePassChannelAndVolume) {
  TempDir dir;
  QuickPlan p;  // two passes: the level comes from pass 1, then the volume grows
  p.stack = "{start_um: 0.0, step_um: 0.5, slices: 40, passes: 2, settle: {time_ms: 2}}";
  const std::string out =
      run_in_pty(kPinhole + " scan " + quote(p.write(dir)) + " --out " + quote(dir.path()));
  ASSERT_THAT(out, HasSubstr("scan quick: completed")) << out;
  EXPECT_GE(std::count(out.begin(), out.end(), '\r'), 2) << "redrawn in place";
  const std::size_t last = out.rfind("\r[");
  ASSERT_NE(last, std::string::npos) << out;
  const std::string bar = out.substr(last, out.find('\n', last) - last);
  EXPECT_THAT(bar, HasSubstr("] 100%"));
  EXPECT_THAT(bar, HasSubstr("slice 20/20"));
  EXPECT_THAT(bar, HasSubstr("pass 2/2"));
  EXPECT_THAT(bar, HasSubstr("channel red"));
  EXPECT_THAT(bar, HasSubstr("elapsed "));
  EXPECT_THAT(bar, HasSubstr("ETA "));
  EXPECT_THAT(bar, HasSubstr("live volume 17"));  // the bead's 1767 um3, not 0
  EXPECT_THAT(out, Not(HasSubstr("progress ")));  // no plain lines on a terminal
}

TEST(ProgressCli, APipeGetsLabelledPlainLines) {
  TempDir dir;
  const auto r = pinhole("scan " + quote(QuickPlan{}.write(dir)) + " --out " + quote(dir.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_THAT(r.err,
              HasSubstr("progress 20/20 frames (100 %): slice 20 of 20, pass 1 of 1, channel red"));
  EXPECT_THAT(r.err, HasSubstr("elapsed "));
  EXPECT_THAT(r.err, HasSubstr(" ETA "));
  EXPECT_THAT(r.err, HasSubstr("instrument clock "));  // the simulated time, labelled
}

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
