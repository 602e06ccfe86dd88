// Each kind of bad configuration gives one error naming file:line:column, the key path and what was expected.
#include "pinhole/drivers/config_node.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "temp_file.hpp"

using pinhole::drivers::ConfigError;
using pinhole::drivers::ConfigNode;
using ::testing::HasSubstr;

namespace {

// The message of the ConfigError `f` throws; fails the test when it does not throw one.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return "";
}

const char* kStack =
    "name: bead\n"            // 1
    "stack:\n"                // 2
    "  start_um: 0\n"         // 3
    "  step_um: -0.2\n"       // 4
    "  slices: many\n"        // 5
    "  stepum: 3\n"           // 6
    "  direction: sideways\n" // 7
    "  quoted: \"5\"\n"       // 8
    "  list: [1, 2]\n";       // 9

TEST(ConfigNode, OutOfRangeNamesFileLineColumnKeyAndValue) {
  const auto root = ConfigNode::parse(kStack, "config/scans/bead.yaml");
  EXPECT_EQ(error_of([&] { root.child("stack").positive("step_um"); }),
            "config/scans/bead.yaml:4:12: stack.step_um must be > 0 (got -0.2)");
  EXPECT_EQ(error_of([&] { root.child("stack").number_in("start_um", 1, 5); }),
            "config/scans/bead.yaml:3:13: stack.start_um must be between 1 and 5 (got 0)");
}

TEST(ConfigNode, WrongTypeSaysWhatWasExpected) {
  const auto root = ConfigNode::parse(kStack, "plan.yaml");
  const auto stack = root.child("stack");
  EXPECT_EQ(error_of([&] { stack.integer("slices"); }),
            "plan.yaml:5:11: stack.slices must be an integer (got 'many')");
  EXPECT_EQ(error_of([&] { stack.number("quoted"); }),
            "plan.yaml:8:11: stack.quoted must be a number (got '5')");
  EXPECT_EQ(error_of([&] { stack.number("list"); }),
            "plan.yaml:9:9: stack.list must be a number (got a list)");
  EXPECT_EQ(error_of([&] { root.child("name").elements(); }),
            "plan.yaml:1:7: name must be a list (got 'bead')");
  EXPECT_EQ(error_of([&] { stack.child("start_um").as_bool(); }),
            "plan.yaml:3:13: stack.start_um must be true or false (got '0')");
}

TEST(ConfigNode, MissingRequiredKeyPointsAtItsParent) {
  const auto root = ConfigNode::parse(kStack, "plan.yaml");
  EXPECT_EQ(error_of([&] { root.child("stack").child("stop_um"); }),
            "plan.yaml:3:3: stack.stop_um is required");
  EXPECT_EQ(error_of([&] { root.child("channels"); }), "plan.yaml:1:1: channels is required");
}

TEST(ConfigNode, UnknownKeyListsTheKnownOnes) {
  const auto root = ConfigNode::parse(kStack, "plan.yaml");
  const std::string message = error_of([&] {
    root.child("stack").allow_only({"start_um", "step_um", "slices", "direction", "quoted", "list"});
  });
  EXPECT_THAT(message, HasSubstr("plan.yaml:6:3: stack.stepum is not a known key (expected one of: "
                                 "start_um, step_um, slices, direction, quoted, list)"));
}

TEST(ConfigNode, DuplicateKeyIsAnError) {
  const auto root = ConfigNode::parse("a: 1\nb: 2\na: 3\n", "dup.yaml");
  EXPECT_EQ(error_of([&] { root.allow_only({"a", "b"}); }), "dup.yaml:3:1: a is given twice");
}

TEST(ConfigNode, ChoiceListsTheOptions) {
  const auto root = ConfigNode::parse(kStack, "plan.yaml");
  EXPECT_EQ(error_of([&] { root.child("stack").choice("direction", {"up", "alternating"}); }),
            "plan.yaml:7:14: stack.direction must be one of up, alternating (got 'sideways')");
}

TEST(ConfigNode, SyntaxErrorHasItsPosition) {
  const std::string message = error_of([] { ConfigNode::parse("a: [1, 2\nb: 3\n", "broken.yaml"); });
  EXPECT_THAT(message, HasSubstr("broken.yaml:"));
  EXPECT_THAT(message, HasSubstr("invalid YAML"));
}

TEST(ConfigNode, TopLevelMustBeAMapping) {
  EXPECT_EQ(error_of([] { ConfigNode::parse("- 1\n- 2\n", "list.yaml"); }),
            "list.yaml:1:1: top level must be a mapping (got a list)");
  EXPECT_THAT(error_of([] { ConfigNode::parse("", "empty.yaml"); }),
              HasSubstr("empty.yaml:1:1: top level must be a mapping (got nothing)"));
}

TEST(ConfigNode, NonFiniteNumbersAreRefused) {
  const auto root = ConfigNode::parse("a: .nan\nb: .inf\nc: 1e999\n", "f.yaml");
  EXPECT_THAT(error_of([&] { root.number("a"); }), HasSubstr("f.yaml:1:4: a must be a finite number"));
  EXPECT_THAT(error_of([&] { root.number("b"); }), HasSubstr("b must be a finite number"));
  EXPECT_THAT(error_of([&] { root.number("c"); }), HasSubstr("c must be a number (got '1e999')"));
}

TEST(ConfigNode, ListElementsCarryTheirIndex) {
  const auto root = ConfigNode::parse("channels:\n  - name: a\n  - name: 3\n    gain: x\n", "p.yaml");
  const auto channels = root.child("channels").elements();
  ASSERT_EQ(channels.size(), 2u);
  EXPECT_EQ(error_of([&] { channels[1].number("gain"); }),
            "p.yaml:4:11: channels[1].gain must be a number (got 'x')");
}

TEST(ConfigNode, MissingFileIsAClearError) {
  EXPECT_EQ(error_of([] { ConfigNode::load_file("/nonexistent/plan.yaml"); }),
            "/nonexistent/plan.yaml: no such file");
}

TEST(ConfigNode, PathsResolveAgainstTheFilesFolder) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("scans/plan.yaml", "hardware: ../hardware/sim.yaml\n");
  const auto root = ConfigNode::load_file(file);
  EXPECT_EQ(root.resolve_path(root.string("hardware")), dir.path() / "hardware/sim.yaml");
  EXPECT_EQ(root.resolve_path("/abs/x.yaml"), std::filesystem::path("/abs/x.yaml"));
}

}  // namespace

namespace {

TEST(ConfigNode, WithValueOverridesOneScalarAndKeepsTheFolder) {
  pinhole::test::TempDir dir;
  const auto file = dir.write("hw/sim.yaml", "simulation:\n  specimen: ../specimens/bead.yaml\n  seed: 1\n");
  const auto root = ConfigNode::load_file(file);
  const auto changed = root.with_value("simulation.specimen", "other.yaml");
  EXPECT_EQ(changed.child("simulation").string("specimen"), "other.yaml");
  EXPECT_EQ(changed.child("simulation").integer("seed"), 1);
  EXPECT_EQ(changed.resolve_path("x.yaml"), dir.path() / "hw/x.yaml");
  EXPECT_EQ(root.child("simulation").string("specimen"), "../specimens/bead.yaml");  // the original stays
  const auto added = root.with_value("simulation.realtime", "true");
  EXPECT_TRUE(added.child("simulation").child("realtime").as_bool());
}

}  // namespace
