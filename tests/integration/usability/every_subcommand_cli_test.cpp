// Every subcommand as a stranger meets it: --help works, no arguments or a
// wrong one is refused (exit 2) naming the command and where its usage is, a
// file that is not there is named as such.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quick_plan.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace pinhole::test {
namespace {

const std::vector<std::string> kCommands = {
    "scan",    "measure",  "validate", "submit", "status",    "watch",     "cancel",
    "devices", "simulate", "recover",  "psf",    "calibrate", "reproduce", "export"};

TEST(EverySubcommandCli, HelpWorksForEveryCommand) {
  for (const std::string& c : kCommands) {
    const auto r = pinhole(c + " --help");
    EXPECT_EQ(r.exit_code, 0) << c;
    EXPECT_THAT(r.out, HasSubstr("Usage")) << c;
  }
}

TEST(EverySubcommandCli, MissingArgumentsNameTheCommandAndItsHelp) {
  for (const char* c : {"scan", "measure", "validate", "submit", "watch", "cancel", "simulate",
                        "recover", "psf", "reproduce", "export"}) {
    const auto r = pinhole(std::string(c));
    EXPECT_EQ(r.exit_code, 2) << c;
    EXPECT_THAT(r.err, HasSubstr("pinhole " + std::string(c) + ": ")) << c;
    EXPECT_THAT(r.err, HasSubstr("pinhole " + std::string(c) + " --help")) << c;
  }
  const auto calibrate = pinhole("calibrate");
  EXPECT_EQ(calibrate.exit_code, 2);
  EXPECT_THAT(calibrate.err, HasSubstr("pinhole calibrate: "));
  EXPECT_THAT(calibrate.err, HasSubstr("bleedthrough"));
  const auto unknown = pinhole("scan --frobnicate " + kSource + "/config/scans/bead-quick.yaml");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_THAT(unknown.err, HasSubstr("pinhole scan: "));
  EXPECT_THAT(unknown.err, HasSubstr("--frobnicate"));
}

TEST(EverySubcommandCli, AFileThatIsNotThereIsSaidSo) {
  for (const std::string c : {"scan ", "validate ", "scan --dry-run "}) {
    const auto r = pinhole(c + "/nonexistent/plan.yaml");
    EXPECT_EQ(r.exit_code, 2) << c;
    EXPECT_EQ(r.err, "/nonexistent/plan.yaml: no such file\n") << c;
  }
  const auto simulate = pinhole("simulate " + kSource +
                                "/config/specimens/bead.yaml --plan /nonexistent/plan.yaml "
                                "--out /tmp/never.ome.tif");
  EXPECT_EQ(simulate.exit_code, 2);
  EXPECT_THAT(simulate.err, HasSubstr("/nonexistent/plan.yaml: no such file"));
  EXPECT_THAT(simulate.err, Not(HasSubstr(":0:0")));
}

}  // namespace
}  // namespace pinhole::test
