// The engine against in-test fake devices: order of frames, metadata, retries,
// failures and cancellation.
#include "pinhole/acquisition/engine/engine.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "collecting_sink.hpp"
#include "fake_devices.hpp"

using namespace pinhole::acquisition;
using namespace pinhole;
using ::testing::HasSubstr;

namespace {

struct Rig {
  Instrument instrument;
  test::FakeStage* stage;
  test::FakeDetector* detector;
  test::FakeLightPath* light;
  Rig() {
    instrument.name = "fake";
    instrument.pixel_um = 0.2;
    instrument.context = std::make_unique<drivers::DeviceContext>(
        drivers::ConfigNode::parse("name: fake\n", "fake.yaml"));
    auto s = std::make_unique<test::FakeStage>();
    auto d = std::make_unique<test::FakeDetector>();
    auto l = std::make_unique<test::FakeLightPath>();
    stage = s.get();
    detector = d.get();
    light = l.get();
    instrument.stage = std::move(s);
    instrument.detector = std::move(d);
    instrument.light_path = std::move(l);
    instrument.clock = std::make_shared<test::ManualClock>();
  }
};

ScanPlan plan(int slices, int passes, int channels) {
  ScanPlan p;
  p.name = "t";
  p.grid = {1.0, 0.5, slices};
  p.passes.count = passes;
  for (int c = 0; c < channels; ++c) {
    ChannelPlan ch;
    ch.name = "ch" + std::to_string(c);
    ch.light.laser_line_nm = c == 0 ? 488 : 561;
    ch.detector.roi = {0, 0, 8, 4};
    p.channels.push_back(ch);
  }
  return p;
}

using test::CollectingSink;

std::vector<FramePtr> run(Rig& rig, const ScanPlan& p, EngineOutcome& outcome,
                          ScanControl* control = nullptr) {
  FrameBus bus;
  auto sink = std::make_shared<CollectingSink>();
  bus.add_sink(sink, DeliveryPolicy::Lossless);
  bus.start();
  ScanControl local;
  Engine engine(rig.instrument, p);
  outcome = engine.run(bus, control ? *control : local);
  bus.close(outcome.state);
  return sink->frames;
}

TEST(Engine, DualPassVisitsEvenThenOddGridPositionsAndStampsEveryFrame) {
  Rig rig;
  rig.stage->readback_error_um = 0.003;
  EngineOutcome outcome;
  const auto frames = run(rig, plan(10, 2, 1), outcome);
  EXPECT_EQ(outcome.state, ScanState::Completed);
  ASSERT_EQ(frames.size(), 10u);
  const std::vector<int> expected = {0, 2, 4, 6, 8, 1, 3, 5, 7, 9};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& m = frames[i]->meta;
    EXPECT_EQ(m.grid_index, expected[i]);
    EXPECT_EQ(m.pass, i < 5 ? 0 : 1);
    EXPECT_EQ(m.pass_slice, static_cast<int>(i % 5));
    EXPECT_DOUBLE_EQ(m.z_commanded_um, 1.0 + 0.5 * expected[i]);
    EXPECT_DOUBLE_EQ(m.z_readback_um, m.z_commanded_um + 0.003);  // read-back, not the plan
    EXPECT_EQ(m.channel, "ch0");
  }
  EXPECT_EQ(rig.detector->configures, 1);  // one channel: configured once
  EXPECT_FALSE(rig.detector->running);     // stopped at the end
}

TEST(Engine, FrameSequentialChannelsShareEachZ) {
  Rig rig;
  EngineOutcome outcome;
  const auto frames = run(rig, plan(3, 1, 2), outcome);
  ASSERT_EQ(frames.size(), 6u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i]->meta.channel_index, static_cast<int>(i % 2));
    EXPECT_EQ(frames[i]->meta.grid_index, static_cast<int>(i / 2));
    EXPECT_DOUBLE_EQ(frames[i]->meta.laser_line_nm, i % 2 ? 561 : 488);
  }
  EXPECT_EQ(rig.stage->moves.size(), 3u);
  ASSERT_EQ(rig.light->history.size(), 6u);
}

TEST(Engine, FrameTimeoutIsRetriedThenSucceeds) {
  Rig rig;
  rig.detector->fail_grab = [](int grab) { return grab == 2; };
  EngineOutcome outcome;
  const auto frames = run(rig, plan(4, 1, 1), outcome);
  EXPECT_EQ(outcome.state, ScanState::Completed);
  EXPECT_EQ(outcome.grab_retries, 1);
  EXPECT_EQ(frames.size(), 4u);
}

TEST(Engine, PersistentTimeoutFailsTheScanKeepingTheFramesSoFar) {
  Rig rig;
  rig.detector->fail_grab = [](int grab) { return grab >= 3; };
  EngineOutcome outcome;
  const auto frames = run(rig, plan(6, 1, 1), outcome);
  EXPECT_EQ(outcome.state, ScanState::Failed);
  EXPECT_THAT(outcome.reason, HasSubstr("fake-camera: grab failed: no frame"));
  EXPECT_EQ(frames.size(), 2u);
  EXPECT_EQ(outcome.frames_published, 2);
  ASSERT_EQ(outcome.faults.size(), 1u);
  EXPECT_EQ(outcome.faults[0].kind, "frame_timeout");
  EXPECT_EQ(outcome.faults[0].grid_index, 2);
  EXPECT_EQ(outcome.faults[0].retries, Engine::kAttempts - 1);
}

TEST(Engine, WrongSizeFrameNeverReachesASinkAndIsRetaken) {
  Rig rig;
  rig.detector->wrong_size_at = 3;
  EngineOutcome outcome;
  const auto frames = run(rig, plan(6, 1, 1), outcome);
  EXPECT_EQ(outcome.state, ScanState::Completed);
  ASSERT_EQ(frames.size(), 6u);
  for (const auto& f : frames) EXPECT_EQ(f->width, 8u);
  ASSERT_EQ(outcome.faults.size(), 1u);
  EXPECT_EQ(outcome.faults[0].kind, "wrong_size_frame");
  EXPECT_EQ(outcome.faults[0].grid_index, 2);  // the third grab belongs to slice 2
  EXPECT_THAT(outcome.faults[0].message, HasSubstr("frame of 9x4 Mono8 (36 bytes), expected 8x4 Mono8"));
  EXPECT_TRUE(outcome.faults[0].recovered);
}

TEST(Engine, PersistentWrongSizeFramesFailTheScan) {
  Rig rig;
  rig.detector->wrong_size_at = 3;
  rig.detector->fail_grab = [&](int grab) {
    if (grab >= 3) rig.detector->wrong_size_at = grab;  // every grab from the third on is wrong
    return false;
  };
  EngineOutcome outcome;
  const auto frames = run(rig, plan(6, 1, 1), outcome);
  EXPECT_EQ(outcome.state, ScanState::Failed);
  EXPECT_EQ(frames.size(), 2u);
  ASSERT_FALSE(outcome.faults.empty());
  EXPECT_EQ(outcome.faults.back().kind, "wrong_size_frame");
  EXPECT_EQ(outcome.faults.back().retries, Engine::kAttempts - 1);
  EXPECT_FALSE(outcome.faults.back().recovered);
}

TEST(Engine, PositionOutsideToleranceFailsWithTheReadBack) {
  Rig rig;
  rig.stage->readback_error_um = 0.5;
  ScanPlan p = plan(4, 1, 1);
  p.settle.tolerance_um = 0.05;
  p.settle.timeout_ms = 20;
  EngineOutcome outcome;
  const auto frames = run(rig, p, outcome);
  EXPECT_EQ(outcome.state, ScanState::Failed);
  EXPECT_THAT(outcome.reason, HasSubstr("fake-stage: settle at 1.0000 um failed: read-back 1.5000 um"));
  EXPECT_TRUE(frames.empty());
}

TEST(Engine, PlanOutsideTravelIsRefusedBeforeMoving) {
  Rig rig;
  ScanPlan p = plan(4, 1, 1);
  p.grid.start_um = 49;  // 49 + 3 * 0.5 > 50
  EngineOutcome outcome;
  run(rig, p, outcome);
  EXPECT_EQ(outcome.state, ScanState::Failed);
  EXPECT_THAT(outcome.reason, HasSubstr("outside the travel [-50, 50] um"));
  EXPECT_TRUE(rig.stage->moves.empty());
}

TEST(Engine, CancelStopsAtASliceBoundary) {
  Rig rig;
  ScanControl control;
  rig.detector->fail_grab = [&](int grab) {
    if (grab == 3) control.cancel = true;  // requested while slice 3 is being taken
    return false;
  };
  EngineOutcome outcome;
  const auto frames = run(rig, plan(8, 2, 1), outcome, &control);
  EXPECT_EQ(outcome.state, ScanState::Cancelled);
  EXPECT_EQ(frames.size(), 3u);  // the slice in progress completes
}

}  // namespace
