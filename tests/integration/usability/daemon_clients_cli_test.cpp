// The daemon's clients as a stranger reads them: without a daemon, `pinhole
// status` names the URL it tried and pinholed; `status ID` prints its labels
// whole; `submit --wait` ends with the results table and where the stack is,
// the numbers of `pinhole scan`; `-v` works before and after the subcommand.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "daemon_process.hpp"
#include "quick_plan.hpp"

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

TEST(DaemonClientsCli, WithoutADaemonStatusNamesTheUrlAndPinholed) {
  const std::string url = "http://127.0.0.1:1";  // port 1: nothing listens there
  const auto r = pinhole("status --daemon " + url);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("no answer from pinholed at " + url));
  EXPECT_THAT(r.err, HasSubstr("could not connect"));
  EXPECT_THAT(r.err, HasSubstr("is pinholed running"));
  EXPECT_THAT(r.err, HasSubstr("--daemon URL"));
  EXPECT_THAT(r.err, Not(HasSubstr("Connection\n")));
}

class DaemonScan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    daemon_ = new DaemonProcess(dir_->path() / "state");
    plan_ = QuickPlan{}.write(*dir_);
    submitted_ = new CommandResult(
        pinhole("submit --wait -q --daemon " + daemon_->url() + " " + quote(plan_)));
  }
  static void TearDownTestSuite() {
    delete submitted_;
    delete daemon_;
    delete dir_;
  }
  void SetUp() override { ASSERT_EQ(submitted_->exit_code, 0) << submitted_->err; }
  static inline TempDir* dir_ = nullptr;
  static inline DaemonProcess* daemon_ = nullptr;
  static inline fs::path plan_;
  static inline CommandResult* submitted_ = nullptr;
};

TEST_F(DaemonScan, StatusOfOneScanPrintsItsLabelsWhole) {
  const auto r = pinhole("status 000001-quick --daemon " + daemon_->url());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* label : {"submitted ", "started   ", "finished  "})
    EXPECT_THAT(r.out, HasSubstr(label));
  for (const char* cut : {"submitted_", "started_a", "finished_"})
    EXPECT_THAT(r.out, Not(HasSubstr(cut)));
}

TEST_F(DaemonScan, SubmitWaitEndsWithTheResultsAndWhereTheStackIs) {
  const std::string& out = submitted_->out;
  EXPECT_THAT(out, HasSubstr("scan 000001-quick: done"));
  const fs::path stack = dir_->path() / "state" / "scans" / "000001-quick" / "quick.ome.tif";
  ASSERT_TRUE(fs::exists(stack));
  EXPECT_THAT(out, HasSubstr("stack  " + fs::canonical(stack).string()));
  EXPECT_THAT(out, HasSubstr("report " +
                             fs::canonical(stack.parent_path() / "quick.report.json").string()));
  // The table `pinhole scan` prints of the same plan on its own instrument, row for row.
  const auto cli = pinhole("scan -q " + quote(plan_) + " --out " + quote(dir_->path() / "cli"));
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  const std::string table = cli.out.substr(cli.out.find("channel  obj"));
  EXPECT_THAT(out, HasSubstr(table));
}

TEST(DaemonClientsCli, VerboseWorksBeforeAndAfterTheSubcommandAndSaysMore) {
  TempDir dir;
  const fs::path plan = QuickPlan{}.write(dir);
  const auto quiet = pinhole("scan -q " + quote(plan) + " --out " + quote(dir.path() / "a"));
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_THAT(quiet.err, Not(HasSubstr("info: ")));
  const auto before = pinhole("-v scan -q " + quote(plan) + " --out " + quote(dir.path() / "b"));
  const auto after =
      pinhole("scan -q " + quote(plan) + " --out " + quote(dir.path() / "c") + " -v");
  for (const CommandResult* r : {&before, &after}) {
    ASSERT_EQ(r->exit_code, 0) << r->err;
    EXPECT_THAT(r->err, HasSubstr("info: instrument sim-confocal"));
    EXPECT_THAT(r->err, HasSubstr("info: channel red: Texas Red"));
    EXPECT_THAT(r->err, HasSubstr("info: sink "));
  }
}

}  // namespace
}  // namespace pinhole::test
