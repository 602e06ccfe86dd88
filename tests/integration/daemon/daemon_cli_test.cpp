// `pinhole submit --wait`, `status`, `watch` and `cancel` against a live daemon.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_process.hpp"

namespace pinhole::test {
namespace {

using ::testing::HasSubstr;

TEST(DaemonCli, SubmitWaitStatusWatchAndCancel) {
  TempDir dir;
  DaemonProcess daemon(dir.path() / "state");
  const std::string pinhole = std::string(PINHOLE_BIN) + " ";
  const std::string at = " --daemon " + daemon.url();
  const auto plan = dir.write("plan.yaml", small_plan("cli"));

  const CommandResult submitted = run_command(pinhole + "submit --wait" + at + " " + plan.string());
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  EXPECT_THAT(submitted.out, HasSubstr("000001-cli\n"));
  EXPECT_THAT(submitted.out, HasSubstr("scan 000001-cli: done"));
  EXPECT_THAT(submitted.err, HasSubstr("final red object 1: volume"));

  const CommandResult listed = run_command(pinhole + "status" + at);
  EXPECT_EQ(listed.exit_code, 0);
  EXPECT_THAT(listed.out, HasSubstr("000001-cli"));
  const CommandResult one = run_command(pinhole + "status 000001-cli" + at);
  EXPECT_THAT(one.out, HasSubstr("state     done"));
  EXPECT_THAT(one.out, HasSubstr("stack     cli.ome.tif"));
  const CommandResult watched = run_command(pinhole + "watch -q 000001-cli" + at);
  EXPECT_EQ(watched.exit_code, 0);
  EXPECT_THAT(watched.out, HasSubstr("done"));
  const CommandResult late_cancel = run_command(pinhole + "cancel 000001-cli" + at);
  EXPECT_EQ(late_cancel.exit_code, 2);
  EXPECT_THAT(late_cancel.err, HasSubstr("already ended"));

  const auto bad = dir.write("bad.yaml", "name: [\n");
  const CommandResult refused = run_command(pinhole + "submit" + at + " " + bad.string());
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.err, HasSubstr("request body:2:1: invalid YAML"));
  EXPECT_EQ(run_command(pinhole + "status ../x" + at).exit_code, 2);
  const CommandResult nobody = run_command(pinhole + "status --daemon http://127.0.0.1:1");
  EXPECT_EQ(nobody.exit_code, 1);
  EXPECT_THAT(nobody.err, HasSubstr("no answer from pinholed at http://127.0.0.1:1"));
}

}  // namespace
}  // namespace pinhole::test
