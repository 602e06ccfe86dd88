// What a plan derives is bounded like what it states: slice counts from a
// centre and range or from a stop and step; text values that JSON and OME
// cannot hold are refused at their key; config files that are not regular
// files of a sane size are refused unread, without quoting what is in them.
#include <sys/stat.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/acquisition/plan/scan_plan.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using pinhole::drivers::ConfigError;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

std::string plan_with(const std::string& stack, const std::string& extra = "",
                      const std::string& dyes = kConfig + "/dyes.yaml") {
  return "name: t\nhardware: " + kConfig + "/hardware/sim.yaml\ndyes: " + dyes + "\nstack: " + stack + "\n" + extra +
         "channels:\n  - {name: red, dye: Texas Red, laser_power_pct: 20, gain: 700, pixel_dwell_us: 2}\n";
}

// The error's text after the file name, or "slices: N" when the plan is accepted.
std::string outcome_of(const std::string& text) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("plan.yaml", text);
  try {
    return "slices: " + std::to_string(load_plan(file).grid.slices);
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    return message.rfind(file.string(), 0) == 0 ? message.substr(file.string().size()) : message;
  }
}

TEST(PlanBounds, ACentreAndRangeTakeAtMostAsManySlicesAsAnExplicitCount) {
  EXPECT_THAT(outcome_of(plan_with("{centre_um: 5, range_um: 10, slices: 4294967301}")),
              HasSubstr("stack.slices must be between 2 and 100000 with a range (got 4294967301)"));
  EXPECT_THAT(outcome_of(plan_with("{centre_um: 5, range_um: 10, slices: 10000000}")),
              HasSubstr("stack.slices must be between 2 and 100000"));
  EXPECT_THAT(outcome_of(plan_with("{centre_um: 5, range_um: 10, slices: -3}")), HasSubstr("stack.slices must be"));
  EXPECT_EQ(outcome_of(plan_with("{centre_um: 5, range_um: 10, slices: 100000}")), "slices: 100000");
  EXPECT_EQ(outcome_of(plan_with("{centre_um: 5, range_um: 10, slices: 2}")), "slices: 2");
}

TEST(PlanBounds, AStopAndStepTakeAtMostAsManySlicesAsAnExplicitCount) {
  EXPECT_THAT(outcome_of(plan_with("{start_um: 0, stop_um: 10, step_um: 0.000000001}")),
              HasSubstr("stack.stop_um gives 10000000001 slices at a step of 1e-09 um; at most 100000 are allowed"));
  // A step so small that the count is infinite in double precision.
  EXPECT_THAT(outcome_of(plan_with("{start_um: 0, stop_um: 1e300, step_um: 1e-300}")),
              HasSubstr("stack.stop_um gives inf slices"));
  EXPECT_THAT(outcome_of(plan_with("{start_um: 0, stop_um: 2147483.648, step_um: 0.001}")),
              HasSubstr("at most 100000 are allowed"));
  EXPECT_EQ(outcome_of(plan_with("{start_um: 0, stop_um: 99.999, step_um: 0.001}")), "slices: 100000");
  EXPECT_THAT(outcome_of(plan_with("{start_um: 0, stop_um: 100.000, step_um: 0.001}")),
              HasSubstr("gives 100001 slices"));
  EXPECT_EQ(outcome_of(plan_with("{start_um: 0, stop_um: 3, step_um: 1}")), "slices: 4");
  EXPECT_THAT(outcome_of(plan_with("{start_um: 0, step_um: 1, slices: 100001}")),
              HasSubstr("stack.slices must be between 1 and 100000"));
}

TEST(PlanBounds, TextThatIsNotUtf8IsRefusedAtItsKey) {
  const std::string stack = "{start_um: 0, step_um: 1, slices: 4}";
  EXPECT_THAT(outcome_of(plan_with(stack, "description: \"caf\xff\"\n")),
              HasSubstr(":5:14: description must be UTF-8 text without control characters (byte 0xFF is not UTF-8 "
                        "at byte 3)"));
  std::string bad_name = plan_with(stack);
  bad_name.replace(0, 7, "name: t\xc3\x28\n");  // a truncated two-byte sequence
  EXPECT_THAT(outcome_of(bad_name), HasSubstr(":1:7: name must be UTF-8 text"));
  std::string overlong = plan_with(stack);
  overlong.replace(0, 7, "name: t\xc0\xaf\n");  // "/" spelt in two bytes
  EXPECT_THAT(outcome_of(overlong), HasSubstr("name must be UTF-8 text without control characters (byte 0xC0 is not UTF-8 at byte 1)"));
  EXPECT_THAT(outcome_of(plan_with(stack, "description: \"bell \\a\"\n")),
              HasSubstr("description must be UTF-8 text without control characters (control character U+0007"));
  std::string bad_dye = plan_with(stack);
  bad_dye.replace(bad_dye.find("Texas Red"), 9, "Texas\xed\xa0\x80Red");  // a surrogate
  EXPECT_THAT(outcome_of(bad_dye), HasSubstr("channels[0].dye must be UTF-8 text"));
  EXPECT_THAT(outcome_of(plan_with(stack, "\xfe\xff: 1\n")), HasSubstr("has a key that is not UTF-8 text"));
  // Text in any script is fine.
  EXPECT_EQ(outcome_of(plan_with(stack, "description: \"Zellkern, 15 \xc2\xb5m, \xe7\xb4\xb0\xe8\x83\x9e \xf0\x9f\x94\xac\"\n")),
            "slices: 4");
}

TEST(PlanBounds, ConfigFilesMustBeRegularFilesOfASaneSize) {
  pinhole::test::TempDir dir;
  const std::string stack = "{start_um: 0, step_um: 1, slices: 4}";
  EXPECT_THAT(outcome_of(plan_with(stack, "", "/dev/zero")),
              HasSubstr("dyes cannot read dye library /dev/zero: is a character device; config files must be regular files"));
  EXPECT_THAT(outcome_of(plan_with(stack, "", dir.path().string())), HasSubstr("is a directory"));
  const auto fifo = dir.path() / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THAT(outcome_of(plan_with(stack, "", fifo.string())), HasSubstr("is a FIFO"));  // and does not hang
  const auto big = dir.write("big.yaml", "dyes:\n" + std::string(5 * 1024 * 1024, '#') + "\n");
  EXPECT_THAT(outcome_of(plan_with(stack, "", big.string())), HasSubstr("bytes; config files are at most 4194304 bytes"));
  // A file that is not config at all is named, its contents are not quoted.
  const auto secret = dir.write("secret", "root:$y$j9T$very-secret-hash:19000:0:99999:7:::\n");
  const std::string message = outcome_of(plan_with(stack, "", secret.string()));
  const auto text = dir.write("text", "the first line of some text file\nand its second\n");
  const std::string text_message = outcome_of(plan_with(stack, "", text.string()));
  EXPECT_THAT(text_message, HasSubstr("top level must be a mapping (got a text value)"));
  EXPECT_THAT(text_message, Not(HasSubstr("first line")));
  EXPECT_THAT(message, HasSubstr("secret:1:1: has a key that is not a known key name (expected one of: dyes)"));
  EXPECT_THAT(message, Not(HasSubstr("very-secret-hash")));
}

}  // namespace
