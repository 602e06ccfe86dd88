// A plan the instrument cannot run is refused the same way by `pinhole
// validate`, `pinhole scan --dry-run`, `pinhole scan` and pinholed's
// submission: one line, file:line:column, exit 2, nothing moved or written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "daemon_process.hpp"
#include "quick_plan.hpp"
#include "sim_fault_profile.hpp"

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace pinhole::test {
namespace {

int lines_in(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// The message after the file name, which the daemon gives as "request body".
std::string after_source(const std::string& message, const std::string& source) {
  const auto at = message.find(source);
  return at == std::string::npos ? "(no " + source + " in: " + message + ")"
                                 : message.substr(at + source.size());
}

struct Refused {
  const char* what;
  std::string channel;  // the plan's channel line
  const char* expected;
};

class InstrumentValidationCli : public ::testing::TestWithParam<Refused> {};

TEST_P(InstrumentValidationCli, ValidateDryRunScanAndDaemonRefuseAlike) {
  TempDir dir;
  QuickPlan p;
  p.channel = GetParam().channel;
  const fs::path plan = p.write(dir);
  const fs::path out = dir.path() / "out";
  std::string first;
  for (const std::string& command : std::vector<std::string>{"validate ", "scan --dry-run ",
                                                             "scan -q --out " + quote(out) + " "}) {
    SCOPED_TRACE(command);
    const auto r = pinhole(command + quote(plan));
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_EQ(lines_in(r.err), 1) << r.err;
    EXPECT_THAT(r.err, ::testing::StartsWith(plan.string() + ":7:")) << r.err;
    EXPECT_THAT(r.err, HasSubstr(GetParam().expected));
    EXPECT_THAT(r.out, Not(HasSubstr("stack"))) << "a refused plan names no stack";
    if (first.empty()) first = r.err;
    EXPECT_EQ(r.err, first) << "every command says the same";
  }
  EXPECT_FALSE(fs::exists(out / "quick.ome.tif"));

  // The daemon's plan folder is config/scans: the same plan with paths relative to it.
  TempDir state;
  DaemonProcess daemon(state.path() / "state");
  httplib::Client client = daemon.client();
  const auto reply = client.Post("/api/v1/scans", p.text(), "application/yaml");
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, 400) << reply->body;
  EXPECT_EQ(after_source(json::parse(reply->body).value("error", ""), "request body"),
            after_source(first.substr(0, first.size() - 1), plan.string()));
}

INSTANTIATE_TEST_SUITE_P(
    Plans, InstrumentValidationCli,
    ::testing::Values(Refused{"missing laser line",
                              "{name: red, dye: Texas Red, laser_line_nm: 532, laser_power_pct: "
                              "100, gain: 500, pixel_dwell_us: 4}",
                              "channels[0].laser_line_nm 532 nm is not a laser of sim-confocal"},
                      Refused{
                          "barely excited dye",
                          "{name: blue, dye: DAPI, laser_line_nm: 488, emission_nm: [500, 550], "
                          "laser_power_pct: 100, "
                          "gain: 500, pixel_dwell_us: 4, measure: {iso: auto, min_object_um3: 10}}",
                          "the channel would be noise alone"}),
    [](const auto& info) {
      std::string name = info.param.what;
      std::replace(name.begin(), name.end(), ' ', '_');
      return name;
    });

TEST(InstrumentValidationCli, AGridOutsideTheTravelIsRefusedAtItsStart) {
  TempDir dir;
  QuickPlan p;
  p.stack = "{start_um: 150.0, step_um: 1.0, slices: 20}";
  const fs::path plan = p.write(dir);
  for (const std::string& command : std::vector<std::string>{
           "validate ", "scan --dry-run ", "scan -q --out " + quote(dir.path()) + " "}) {
    const auto r = pinhole(command + quote(plan));
    EXPECT_EQ(r.exit_code, 2) << command << r.err;
    EXPECT_THAT(
        r.err,
        HasSubstr(":4:19: stack.start_um puts z at 150..169 um, outside the stage's travel [-100, "
                  "100] um"))
        << command;
  }
}

TEST(InstrumentValidationCli, AFailedScanNamesTheStackItLeftNotOneThatDoesNotExist) {
  TempDir dir;
  QuickPlan p;
  p.hardware = write_sim_profile_with_faults(dir.path(),
                                             "[{kind: disconnect, device: detector, at_frame: 0}]")
                   .string();
  const auto r = pinhole("scan -q " + quote(p.write(dir)) + " --out " + quote(dir.path() / "out"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.out, HasSubstr("scan quick: failed"));
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "quick.ome.tif"));
  EXPECT_THAT(r.out, Not(HasSubstr("stack  " + (dir.path() / "out" / "quick.ome.tif").string())));
  EXPECT_THAT(r.out, HasSubstr("no stack written"));
  EXPECT_THAT(r.out, HasSubstr("report " + (dir.path() / "out" / "quick.report.json").string()));
}

}  // namespace
}  // namespace pinhole::test
