// Fault injection from YAML raises the driver-interface errors the engine handles.

#include <chrono>

#include <gtest/gtest.h>

#include "pinhole/drivers/device_error.hpp"
#include "pinhole/sim/snapshot.hpp"
#include "test_profile.hpp"

namespace pinhole::sim {
namespace {

using namespace std::chrono_literals;
using testing::make_rig;
using testing::profile_text;

testing::Rig rig_with(const std::string& faults) {
  auto rig = make_rig(profile_text("  faults:\n" + faults));
  drivers::DetectorSettings s;
  s.roi = {0, 0, 64, 64};
  rig.detector->configure(s);
  rig.detector->start();
  return rig;
}

TEST(Faults, DroppedFrameTimesOutAndSkipsItsSequenceNumber) {
  auto rig = rig_with("    - {kind: dropped_frame, at_frame: 1}\n");
  rig.detector->trigger();
  EXPECT_EQ(rig.detector->grab(1000ms).meta.sequence, 0u);
  rig.detector->trigger();
  const double before = rig.context->clock()->now_s();
  EXPECT_THROW(rig.detector->grab(200ms), drivers::TimeoutError);
  EXPECT_NEAR(rig.context->clock()->now_s() - before, 0.2, 1e-9);  // waited the timeout
  rig.detector->trigger();
  EXPECT_EQ(rig.detector->grab(1000ms).meta.sequence, 2u);
}

TEST(Faults, FrameTimeoutDelaysTheFrameForCountGrabs) {
  auto rig = rig_with("    - {kind: frame_timeout, at_frame: 0, count: 2}\n");
  rig.detector->trigger();
  EXPECT_THROW(rig.detector->grab(100ms), drivers::TimeoutError);
  EXPECT_THROW(rig.detector->grab(100ms), drivers::TimeoutError);
  EXPECT_EQ(rig.detector->grab(100ms).meta.sequence, 0u);
}

TEST(Faults, WrongSizeFrameComesBackWithHalfItsRows) {
  auto rig = rig_with("    - {kind: wrong_size_frame, at_frame: 0}\n");
  rig.detector->trigger();
  const auto frame = rig.detector->grab(1000ms);
  EXPECT_EQ(frame.width, 64u);
  EXPECT_EQ(frame.height, 32u);
  EXPECT_EQ(frame.pixels.size(), frame.expected_bytes());
}

TEST(Faults, SlowDetectorMissesAGrabTimeoutThatANormalOneMakes) {
  auto rig = rig_with("    - {kind: slow_detector, factor: 10, at_frame: 1}\n");
  // 64 x 64 at 2 µs + 100 µs flyback = 14.6 ms per frame; 146 ms when slow.
  rig.detector->trigger();
  EXPECT_NO_THROW(rig.detector->grab(50ms));
  rig.detector->trigger();
  EXPECT_THROW(rig.detector->grab(50ms), drivers::TimeoutError);
  EXPECT_NO_THROW(rig.detector->grab(200ms));  // it does arrive, late
}

TEST(Faults, StageStallNeverSettlesAndStageTimeoutThrows) {
  auto rig = rig_with("    - {kind: stage_stall, at_move: 1}\n    - {kind: stage_timeout, at_move: 2}\n");
  auto clock = rig.context->clock();
  rig.stage->move_to(1.0);
  clock->sleep_for_s(1.0);
  EXPECT_FALSE(rig.stage->is_moving());
  rig.stage->move_to(2.0);
  clock->sleep_for_s(10.0);
  EXPECT_TRUE(rig.stage->is_moving());
  EXPECT_NEAR(rig.stage->position_um(), 1.0, 0.01);
  EXPECT_THROW(rig.stage->move_to(3.0), drivers::TimeoutError);
}

TEST(Faults, PositionErrorShowsInTheReadBack) {
  auto rig = rig_with("    - {kind: position_error, at_move: 0, error_um: 0.4}\n");
  rig.stage->move_to(5.0);
  while (rig.stage->is_moving()) rig.context->clock()->sleep_for_s(0.001);
  EXPECT_NEAR(rig.stage->position_um(), 5.4, 0.002);
}

TEST(Faults, DisconnectAtACallFailsThatCallAndEveryLaterOne) {
  auto rig = rig_with(
      "    - {kind: disconnect, device: detector, at_frame: 1}\n"
      "    - {kind: disconnect, device: stage, at_move: 1}\n"
      "    - {kind: disconnect, device: light_path, at_configure: 0}\n");
  rig.detector->trigger();
  rig.detector->grab(1000ms);
  try {
    rig.detector->trigger();
    FAIL();
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.device(), "pmt");
    EXPECT_EQ(e.command(), "trigger");
    EXPECT_NE(e.reply().find("not connected"), std::string::npos);
  }
  EXPECT_THROW(rig.detector->grab(100ms), drivers::DeviceError);
  rig.stage->move_to(1.0);
  EXPECT_THROW(rig.stage->move_to(2.0), drivers::DeviceError);
  EXPECT_THROW(rig.stage->position_um(), drivers::DeviceError);
  EXPECT_THROW(rig.light_path->configure({}), drivers::DeviceError);
}

TEST(Detector, FreeRunDeliversBackToBackFramesAndDropsWhatNobodyGrabbed) {
  auto rig = make_rig(profile_text());
  drivers::DetectorSettings s;
  s.roi = {0, 0, 64, 64};
  s.trigger = drivers::TriggerMode::FreeRun;
  rig.detector->configure(s);
  rig.detector->start();
  const auto a = rig.detector->grab(1000ms), b = rig.detector->grab(1000ms);
  EXPECT_EQ(a.meta.sequence, 0u);
  EXPECT_EQ(b.meta.sequence, 1u);
  EXPECT_NEAR(b.meta.detector_time_s - a.meta.detector_time_s, 64 * (64 * 2.0 + 100) * 1e-6, 1e-9);
  rig.context->clock()->sleep_for_s(0.1);  // ~7 frames pass; only the newest is kept
  EXPECT_GT(rig.detector->grab(1000ms).meta.sequence, 5u);
}

TEST(Detector, ConfigureRejectsBadSettingsWithTheCommandAndReason) {
  auto rig = make_rig(profile_text());
  drivers::DetectorSettings s;
  s.roi = {500, 0, 64, 64};
  EXPECT_THROW(rig.detector->configure(s), drivers::DeviceError);
  s = {};
  s.gain = 5000;
  try {
    rig.detector->configure(s);
    FAIL();
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.command(), "configure gain 5000");
    EXPECT_NE(e.reply().find("PMT voltage"), std::string::npos);
  }
  drivers::LightPathSettings light;
  light.laser_line_nm = 532;
  EXPECT_THROW(rig.light_path->configure(light), drivers::DeviceError);
}

void expect_profile_error(const std::string& text, const std::string& message) {
  try {
    make_rig(text);
    FAIL() << "no error, expected " << message;
  } catch (const drivers::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(Profile, BadValuesNameFileLineColumnAndKey) {
  const std::string good = profile_text();
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  expect_profile_error(with("{na: 1.4, immersion_index: 1.518}", "{na: 1.6, immersion_index: 1.518}"),
                       "test-profile.yaml:7:19: simulation.objective.na must be below the immersion index 1.518 (got 1.6)");
  expect_profile_error(with("  name: focus\n", "  name: focus\n  backlash: 2\n"),
                       "test-profile.yaml:12:3: stage.backlash is not a known key (expected one of: driver, "
                       "name, travel_um, home_um, speed_um_per_s, settle_time_ms, overshoot_fraction, "
                       "backlash_um, position_noise_um, encoder_resolution_um, settle_tolerance_um)");
  expect_profile_error(with("  name: pmt\n", "  name: pmt\n  preset: blinding\n"),
                       "test-profile.yaml:16:11: detector.preset must be one of bright, dim (got 'blinding')");
  expect_profile_error(profile_text("  faults:\n    - {kind: dropped_frame, at_frame: -1}\n"),
                       "test-profile.yaml:9:39: simulation.faults[0].at_frame must be >= 0 (got -1)");
}

TEST(SimInstrument, TakesFramesWithoutAScanAndExportsTruth) {
  SimInstrument instrument(drivers::ConfigNode::load_file(testing::repo_path("config/hardware/sim.yaml")));
  drivers::LightPathSettings light;
  drivers::DetectorSettings s;
  s.roi = {236, 236, 40, 40};
  s.gain = 600;
  s.offset = 10;
  const auto frame = instrument.frame_at(9.2, light, s);
  const auto expected = instrument.expected_photons_at(9.2, light, s);
  EXPECT_EQ(frame.width, 40u);
  EXPECT_EQ(expected.size(), 1600u);
  EXPECT_GT(testing::mean_in(frame, 0, 0, 39, 39), 50.0);  // inside the bead, well above offset
  EXPECT_EQ(instrument.truth().size(), 3u);
  EXPECT_EQ(instrument.context().clock().get(), instrument.world().clock().get());
}

}  // namespace
}  // namespace pinhole::sim
