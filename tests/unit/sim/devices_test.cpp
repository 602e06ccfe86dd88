// The sim devices as the engine sees them: built by the registry from a profile,
// sharing one world and one simulated clock.

#include <chrono>
#include <cmath>

#include <gtest/gtest.h>

#include "pinhole/drivers/device_error.hpp"
#include "pinhole/sim/sim.hpp"
#include "pinhole/sim/sim_clock.hpp"
#include "test_profile.hpp"

namespace pinhole::sim {
namespace {

using namespace std::chrono_literals;
using testing::make_rig;
using testing::profile_text;
using testing::snap;

TEST(SimDevices, ShareOneWorldAndInstallTheSimulatedClock) {
  auto rig = make_rig(profile_text());
  ASSERT_TRUE(rig.world);
  EXPECT_EQ(rig.context->clock().get(), rig.world->clock().get());
  EXPECT_EQ(rig.stage->driver(), "sim");
  EXPECT_EQ(rig.detector->name(), "pmt");
  EXPECT_EQ(rig.light_path->laser_lines_nm().size(), 4u);
}

TEST(SimDevices, GroundTruthIsEmptyWithoutSimDevicesAndExactForTheBead) {
  drivers::DeviceContext empty(drivers::ConfigNode::parse("name: x\n", "x.yaml"));
  EXPECT_TRUE(ground_truth(empty).empty());
  auto rig = make_rig(profile_text());
  const auto truth = ground_truth(*rig.context);
  ASSERT_EQ(truth.size(), 3u);  // whole x CMFDA, whole x Texas Red, union
  for (const auto& t : truth) {
    EXPECT_EQ(t.object, "bead-1");
    EXPECT_NEAR(t.volume_um3, 1767.15, 0.01);
    EXPECT_NEAR(t.area_um2, 706.86, 0.01);
    EXPECT_DOUBLE_EQ(t.centroid_um[2], 9.2);
  }
  EXPECT_EQ(truth.back().dye, "");
}

// What the rig tells acquisition through its context: the simulated
// detector declares its PSF, truth and fresh specimen; a context no sim
// detector was built in (a camera beside a simulated light path) knows none.
TEST(SimDevices, TheSimulatedDetectorDeclaresWhatTheInstrumentKnows) {
  drivers::DeviceContext empty(drivers::ConfigNode::parse("name: x\n", "x.yaml"));
  EXPECT_FALSE(empty.knowledge().psf_sigma_um(561, 615));
  EXPECT_TRUE(empty.knowledge().ground_truth().empty());
  EXPECT_FALSE(empty.knowledge().reopening_restores_the_specimen());

  auto rig = make_rig(profile_text());
  const drivers::InstrumentKnowledge& k = rig.context->knowledge();
  ASSERT_TRUE(k.psf_sigma_um(561, 615));
  EXPECT_EQ(*k.psf_sigma_um(561, 615), *psf_sigma_um(*rig.context, 561, 615));
  EXPECT_GT((*k.psf_sigma_um(561, 615))[2], 2 * (*k.psf_sigma_um(561, 615))[0]);  // axial wider
  EXPECT_EQ(k.ground_truth().size(), ground_truth(*rig.context).size());
  EXPECT_TRUE(k.reopening_restores_the_specimen());
  EXPECT_EQ(rig.detector->detector_type(), "PMT");

  drivers::DeviceContext light_only(drivers::ConfigNode::parse(profile_text(), "test-profile.yaml"));
  drivers::Registry registry;
  register_drivers(registry);
  auto light = registry.make_light_path(light_only.profile().child("light_path"), light_only);
  EXPECT_TRUE(find_world(light_only));  // the world is built ...
  EXPECT_TRUE(light_only.knowledge().ground_truth().empty());  // ... but its truth is not the images'
}

TEST(SimClock, VirtualTimeMovesOnlyWhenWaitedOnAndRealtimeFollowsTheSteadyClock) {
  SimClock virtual_clock(false);
  EXPECT_EQ(virtual_clock.now_s(), 0.0);
  virtual_clock.sleep_for_s(3600.0);  // an hour, instantly
  EXPECT_EQ(virtual_clock.now_s(), 3600.0);
  virtual_clock.sleep_until_s(10.0);  // in the past: no-op
  EXPECT_EQ(virtual_clock.now_s(), 3600.0);
  SimClock real_clock(true);
  const double before = real_clock.now_s();
  real_clock.sleep_for_s(0.01);
  EXPECT_GE(real_clock.now_s() - before, 0.01);  // a real wait happened (lower bound only)
  auto rig = make_rig(profile_text("  realtime: true\n"));
  EXPECT_TRUE(rig.world->clock()->realtime());
}

TEST(SimStage, MovesSettlesOnSimulatedTimeAndReadsBack) {
  auto rig = make_rig(profile_text("", "  settle_time_ms: 20\n  speed_um_per_s: 100\n  position_noise_um: 0\n  backlash_um: 0\n"));
  auto clock = rig.context->clock();
  const double t0 = clock->now_s();
  rig.stage->move_to(10.0);
  EXPECT_TRUE(rig.stage->is_moving());
  clock->sleep_for_s(0.05);  // halfway along the 0.1 s ramp
  EXPECT_TRUE(rig.stage->is_moving());
  EXPECT_NEAR(rig.stage->position_um(), 5.0 * 1.05, 0.01);  // ramping towards the overshoot
  while (rig.stage->is_moving()) clock->sleep_for_s(0.001);
  // Ramp 0.1 s, then the 0.5 µm overshoot decays (tau = 20 ms / 5) below 0.5 nm.
  EXPECT_NEAR(clock->now_s() - t0, 0.1 + 0.004 * std::log(0.5 / 0.0005), 0.002);
  EXPECT_NEAR(rig.stage->position_um(), 10.0, 0.005);
  rig.stage->home();
  while (rig.stage->is_moving()) clock->sleep_for_s(0.001);
  EXPECT_NEAR(rig.stage->position_um(), 0.0, 0.005);
}

TEST(SimStage, RejectsTargetsOutsideTravelNamingDeviceAndCommand) {
  auto rig = make_rig(profile_text("", "  travel_um: [-5, 25]\n"));
  EXPECT_EQ(rig.stage->limits().max_um, 25.0);
  try {
    rig.stage->move_to(30.0);
    FAIL() << "no error";
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.device(), "focus");
    EXPECT_EQ(e.command(), "move_to 30");
    EXPECT_NE(e.reply().find("travel"), std::string::npos);
  }
}

TEST(SimStage, StopFreezesWhereTheStageIs) {
  auto rig = make_rig(profile_text("", "  speed_um_per_s: 100\n"));
  auto clock = rig.context->clock();
  rig.stage->move_to(10.0);
  clock->sleep_for_s(0.03);
  rig.stage->stop();
  EXPECT_FALSE(rig.stage->is_moving());
  const double here = rig.stage->position_um();
  EXPECT_GT(here, 2.0);
  EXPECT_LT(here, 4.0);
  clock->sleep_for_s(1.0);
  EXPECT_EQ(rig.stage->position_um(), here);
}

TEST(SimDetector, FrameHasTheConfiguredSizeAndAdvancesTheClockByTheFrameTime) {
  auto rig = make_rig(profile_text());
  drivers::DetectorSettings s;
  s.roi = {100, 50, 64, 32};
  s.format = drivers::PixelFormat::Mono16;
  s.pixel_dwell_us = 4.0;
  rig.detector->configure(s);
  const double t0 = rig.context->clock()->now_s();
  rig.detector->start();
  rig.detector->trigger();
  const auto frame = rig.detector->grab(1000ms);
  EXPECT_EQ(frame.width, 64u);
  EXPECT_EQ(frame.height, 32u);
  EXPECT_EQ(frame.pixels.size(), frame.expected_bytes());
  const double frame_time = 32 * (64 * 4.0 + 100.0) * 1e-6;
  EXPECT_NEAR(rig.context->clock()->now_s() - t0, frame_time, 1e-9);
  EXPECT_NEAR(frame.meta.detector_time_s, t0 + frame_time, 1e-9);
}

TEST(SimDetector, RendersTheBeadWithBackgroundOutsideAndPlateauInside) {
  auto rig = make_rig(profile_text());
  drivers::DetectorSettings s;
  s.offset = 10;
  s.gain = 600;
  rig.detector->configure(s);
  drivers::LightPathSettings light;  // 488 nm, 10 %, 500-550 nm
  rig.light_path->configure(light);
  const auto frame = snap(rig, 9.2);
  // Centre pixel (256, 256) is at 49.8 µm; the bead spans 49.8 +- 7.5 µm = +-38.5 px.
  const double inside = testing::mean_in(frame, 246, 246, 266, 266);
  const double outside = testing::mean_in(frame, 10, 10, 60, 60);
  EXPECT_NEAR(outside, 10.0, 1.0);
  // Expected: photons = 250 * 2 µs * efficiency(CMFDA) + a little Texas Red; gain 9 (600/700)^7.
  const double gain = 9.0 * std::pow(600.0 / 700.0, 7.0);
  const auto& dyes = rig.world->dyes();
  double photons = 0;
  for (const char* d : {"CMFDA", "Texas Red"}) photons += 500.0 * channel_efficiency(*dyes.find(d), light);
  EXPECT_NEAR((inside - 10.0) / (gain * photons), 1.0, 0.03);
}

}  // namespace
}  // namespace pinhole::sim
