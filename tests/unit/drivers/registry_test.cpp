#include "pinhole/drivers/registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using namespace pinhole::drivers;
using ::testing::HasSubstr;

namespace {

class NullStage final : public Stage {
 public:
  explicit NullStage(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  std::string driver() const override { return "dummy"; }
  TravelLimits limits() const override { return {-1, 1}; }
  void home() override {}
  void move_to(double) override {}
  bool is_moving() override { return false; }
  double position_um() override { return 0; }
  void stop() override {}

 private:
  std::string name_;
};

TEST(Registry, BuildsTheNamedDriverWithItsSection) {
  Registry registry;
  registry.add_stage("dummy", [](const ConfigNode& section, DeviceContext&) {
    section.allow_only({"driver", "name"});
    return std::make_unique<NullStage>(section.string("name"));
  });
  const auto profile = ConfigNode::parse("stage: {driver: dummy, name: focus}\n", "hw.yaml");
  DeviceContext context(profile);
  const auto stage = registry.make_stage(profile.child("stage"), context);
  EXPECT_EQ(stage->name(), "focus");
  EXPECT_EQ(registry.stage_drivers(), std::vector<std::string>{"dummy"});
}

TEST(Registry, UnknownDriverListsTheKnownOnes) {
  Registry registry;
  registry.add_stage("dummy", [](const ConfigNode&, DeviceContext&) {
    return std::make_unique<NullStage>("x");
  });
  const auto profile = ConfigNode::parse("stage:\n  driver: prior\n", "hw.yaml");
  DeviceContext context(profile);
  try {
    registry.make_stage(profile.child("stage"), context);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "hw.yaml:2:11: stage.driver unknown stage driver 'prior' (known: dummy)");
  }
}

TEST(DeviceContext, SharesOneObjectPerKey) {
  DeviceContext context(ConfigNode::parse("a: 1\n", "x"));
  int made = 0;
  auto make = [&] {
    ++made;
    return std::make_shared<int>(42);
  };
  auto first = context.shared<int>("world", make);
  auto second = context.shared<int>("world", make);
  EXPECT_EQ(first, second);
  EXPECT_EQ(made, 1);
}

}  // namespace

TEST(Registry, CheckRunsTheDriversCheckAndNeverOpensTheDevice) {
  Registry registry;
  int opened = 0;
  registry.add_stage(
      "hardware",
      [&](const ConfigNode& section, DeviceContext&) {
        ++opened;
        return std::make_unique<NullStage>(section.string("name"));
      },
      [](const ConfigNode& section) { section.allow_only({"driver", "name"}); });
  registry.add_stage("simulated", [&](const ConfigNode& section, DeviceContext&) {
    ++opened;
    return std::make_unique<NullStage>(section.string("name"));
  });
  const auto profile = ConfigNode::parse(
      "good: {driver: hardware, name: focus}\nbad: {driver: hardware, speed: 3}\nsim: {driver: simulated, name: z}\n"
      "other: {driver: prior}\n",
      "hw.yaml");
  DeviceContext context(profile);
  registry.check_stage(profile.child("good"), context);
  EXPECT_EQ(opened, 0) << "a driver with a check is not built";
  try {
    registry.check_stage(profile.child("bad"), context);
    FAIL() << "the check let an unknown key through";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("hw.yaml:2:25: bad.speed is not a known key"));
  }
  registry.check_stage(profile.child("sim"), context);
  EXPECT_EQ(opened, 1) << "a driver without a check (the simulator) is built";
  EXPECT_THROW(registry.check_stage(profile.child("other"), context), ConfigError);
}
