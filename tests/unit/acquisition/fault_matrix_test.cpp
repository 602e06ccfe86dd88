// The fault matrix (docs/reliability.md) on the simulated instrument: each
// fault injected through simulation.faults, each outcome checked in the
// engine's result, the report (fault, slice, retries) and the stack.
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "sim_fault_profile.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using ::testing::HasSubstr;
using nlohmann::json;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

struct Scan {
  ScanResult result;
  json scan;  // report["scan"]
};

ScanPlan quick_plan(const std::filesystem::path& profile) {
  ScanPlan plan = load_plan(kConfig + "/scans/bead-quick.yaml");
  plan.hardware_profile = profile;
  for (auto& c : plan.channels) c.measure = false;  // the stack and the report are what is checked
  return plan;
}

Scan run_with(const std::string& faults, pinhole::test::TempDir& dir, ScanPlan* custom = nullptr,
              ScanOptions options = {}) {
  const auto profile = pinhole::test::write_sim_profile_with_faults(dir.path() / "hw", faults);
  ScanPlan plan = custom ? *custom : quick_plan(profile);
  plan.hardware_profile = profile;
  Instrument instrument = open_instrument_for(plan, default_registry());
  options.out_dir = dir.path() / "out";
  ScanControl control;
  Scan s{run_scan(plan, instrument, options, control), {}};
  s.scan = s.result.report["scan"];
  return s;
}

std::vector<std::vector<std::uint8_t>> planes_of(const std::filesystem::path& stack) {
  StackReader reader(stack);
  std::vector<std::vector<std::uint8_t>> out;
  for (int z = 0; z < reader.info().size_z; ++z) out.push_back(reader.read_plane(0, z).pixels);
  return out;
}

// ---- frames ---------------------------------------------------------------

TEST(FaultMatrix, FrameTimeoutIsRetriedAfterReArmingAndTheStackEqualsAFaultFreeOne) {
  pinhole::test::TempDir clean_dir, dir;
  const Scan clean = run_with("[]", clean_dir);
  const Scan s = run_with("[{kind: frame_timeout, at_frame: 7, count: 2}]", dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Completed) << s.result.outcome.reason;
  ASSERT_EQ(s.scan["faults"].size(), 1u);
  const json& f = s.scan["faults"][0];
  EXPECT_EQ(f["kind"], "frame_timeout");
  EXPECT_EQ(f["slice"]["grid_index"], 7);
  EXPECT_EQ(f["retries"], 1);
  EXPECT_TRUE(f["recovered"]);
  EXPECT_TRUE(s.scan["fault"].is_null());
  EXPECT_EQ(s.scan["grab_retries"], 1);
  // The late frame is discarded with the re-arm, so no plane is shifted to the next z.
  EXPECT_EQ(planes_of(s.result.stack_path), planes_of(clean.result.stack_path));
}

TEST(FaultMatrix, DroppedFrameIsRetakenAtTheSameZ) {
  pinhole::test::TempDir clean_dir, dir;
  const Scan clean = run_with("[]", clean_dir);
  const Scan s = run_with("[{kind: dropped_frame, at_frame: 4}]", dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Completed) << s.result.outcome.reason;
  ASSERT_EQ(s.scan["faults"].size(), 1u);
  EXPECT_EQ(s.scan["faults"][0]["kind"], "frame_timeout");  // a lost frame looks like one that never comes
  EXPECT_EQ(s.scan["faults"][0]["slice"]["grid_index"], 4);
  EXPECT_THAT(s.scan["faults"][0]["message"].get<std::string>(), HasSubstr("frame 4 lost"));
  const auto a = planes_of(clean.result.stack_path), b = planes_of(s.result.stack_path);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t z = 0; z < 4; ++z) EXPECT_EQ(a[z], b[z]) << "plane " << z << " comes before the drop";
  // After it only the lost exposure's bleaching differs: each plane is still closest to its own z.
  const auto distance = [](const std::vector<std::uint8_t>& x, const std::vector<std::uint8_t>& y) {
    long d = 0;
    for (std::size_t i = 0; i < x.size(); ++i) d += std::abs(int{x[i]} - int{y[i]});
    return d;
  };
  for (std::size_t z = 4; z + 1 < a.size(); ++z) EXPECT_LT(distance(b[z], a[z]), distance(b[z], a[z + 1])) << z;
}

TEST(FaultMatrix, PersistentFrameTimeoutAbortsAfterThreeAttemptsKeepingTheFramesSoFar) {
  pinhole::test::TempDir dir;
  const Scan s = run_with(
      "[{kind: dropped_frame, at_frame: 10}, {kind: dropped_frame, at_frame: 11}, {kind: dropped_frame, at_frame: 12}]",
      dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Failed);
  EXPECT_EQ(s.scan["state"], "failed");
  const json& f = s.scan["fault"];
  ASSERT_TRUE(f.is_object());
  EXPECT_EQ(f["kind"], "frame_timeout");
  EXPECT_EQ(f["slice"]["grid_index"], 10);
  EXPECT_EQ(f["retries"], Engine::kAttempts - 1);
  EXPECT_FALSE(f["recovered"]);
  EXPECT_EQ(s.scan["frames_acquired"], 10);
  StackReader reader(s.result.stack_path);
  EXPECT_EQ(reader.info().size_z, 10);
  EXPECT_TRUE(reader.info().marked_incomplete);
}

TEST(FaultMatrix, WrongSizeFrameIsDiscardedAndRetaken) {
  pinhole::test::TempDir dir;
  const Scan s = run_with("[{kind: wrong_size_frame, at_frame: 3}]", dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Completed) << s.result.outcome.reason;
  ASSERT_EQ(s.scan["faults"].size(), 1u);
  EXPECT_EQ(s.scan["faults"][0]["kind"], "wrong_size_frame");
  EXPECT_EQ(s.scan["faults"][0]["slice"]["grid_index"], 3);
  EXPECT_THAT(s.scan["faults"][0]["message"].get<std::string>(), HasSubstr("frame of 128x64 Mono8"));
  EXPECT_EQ(StackReader(s.result.stack_path).info().size_z, 38);
}

TEST(FaultMatrix, PersistentWrongSizeFramesAbort) {
  pinhole::test::TempDir dir;
  const Scan s = run_with(
      "[{kind: wrong_size_frame, at_frame: 3}, {kind: wrong_size_frame, at_frame: 4}, "
      "{kind: wrong_size_frame, at_frame: 5}]",
      dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Failed);
  EXPECT_EQ(s.scan["fault"]["kind"], "wrong_size_frame");
  EXPECT_EQ(s.scan["fault"]["slice"]["grid_index"], 3);
  EXPECT_EQ(s.scan["fault"]["retries"], 2);
  EXPECT_EQ(StackReader(s.result.stack_path).info().size_z, 3);
}

// ---- stage ----------------------------------------------------------------

TEST(FaultMatrix, StageStallIsStoppedAndTheMoveSentAgain) {
  pinhole::test::TempDir dir;
  const Scan s = run_with("[{kind: stage_stall, at_move: 6}]", dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Completed) << s.result.outcome.reason;
  ASSERT_EQ(s.scan["faults"].size(), 1u);
  EXPECT_EQ(s.scan["faults"][0]["kind"], "stage_stall");
  EXPECT_GE(s.scan["faults"][0]["slice"]["grid_index"].get<int>(), 0);
  EXPECT_EQ(s.scan["faults"][0]["retries"], 1);
  EXPECT_THAT(s.scan["faults"][0]["message"].get<std::string>(), HasSubstr("still moving after 30 s"));
}

TEST(FaultMatrix, StageThatStallsOnEveryRetryAbortsTheScan) {
  pinhole::test::TempDir dir;
  const Scan s = run_with(
      "[{kind: stage_stall, at_move: 6}, {kind: stage_stall, at_move: 7}, {kind: stage_stall, at_move: 8}]", dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Failed);
  EXPECT_EQ(s.scan["fault"]["kind"], "stage_stall");
  EXPECT_EQ(s.scan["fault"]["retries"], 2);
  const int slice = s.scan["fault"]["slice"]["grid_index"];
  EXPECT_EQ(s.scan["frames_acquired"], slice);  // every slice before it is kept
  EXPECT_EQ(StackReader(s.result.stack_path).info().size_z, slice);
}

TEST(FaultMatrix, StageTimeoutIsRetried) {
  pinhole::test::TempDir dir;
  const Scan s = run_with("[{kind: stage_timeout, at_move: 2}]", dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Completed) << s.result.outcome.reason;
  ASSERT_EQ(s.scan["faults"].size(), 1u);
  EXPECT_EQ(s.scan["faults"][0]["kind"], "stage_timeout");
  EXPECT_TRUE(s.scan["faults"][0]["recovered"]);
}

ScanPlan tolerant_plan(pinhole::test::TempDir& dir) {
  ScanPlan plan = quick_plan(dir.path() / "hw" / "sim-faults.yaml");
  plan.settle = {2.0, 0.05, 20.0};
  return plan;
}

TEST(FaultMatrix, PositionOutsideToleranceIsApproachedAgain) {
  pinhole::test::TempDir dir;
  ScanPlan plan = tolerant_plan(dir);
  const Scan s = run_with("[{kind: position_error, at_move: 5, error_um: 0.8}]", dir, &plan);
  EXPECT_EQ(s.result.outcome.state, ScanState::Completed) << s.result.outcome.reason;
  ASSERT_EQ(s.scan["faults"].size(), 1u);
  EXPECT_EQ(s.scan["faults"][0]["kind"], "position_error");
  EXPECT_THAT(s.scan["faults"][0]["message"].get<std::string>(), HasSubstr("um off after 20 ms (tolerance 0.05 um)"));
  // Every plane was taken where it was planned.
  StackReader reader(s.result.stack_path);
  for (int z = 0; z < reader.info().size_z; ++z) {
    EXPECT_NEAR(*reader.info().plane_position_z_um(0, z), 0.5 * z, 0.05) << z;
  }
}

TEST(FaultMatrix, PositionPersistentlyOutsideToleranceAborts) {
  pinhole::test::TempDir dir;
  ScanPlan plan = tolerant_plan(dir);
  const Scan s = run_with(
      "[{kind: position_error, at_move: 5, error_um: 0.8}, {kind: position_error, at_move: 6, error_um: 0.8}, "
      "{kind: position_error, at_move: 7, error_um: 0.8}]",
      dir, &plan);
  EXPECT_EQ(s.result.outcome.state, ScanState::Failed);
  EXPECT_EQ(s.scan["fault"]["kind"], "position_error");
  EXPECT_EQ(s.scan["fault"]["retries"], 2);
  EXPECT_EQ(s.scan["fault"]["device"], "focus");
}

// ---- disconnects: no retry ---------------------------------------------------

TEST(FaultMatrix, DetectorDisconnectAbortsAtOnceNamingTheDevice) {
  pinhole::test::TempDir dir;
  const Scan s = run_with("[{kind: disconnect, device: detector, at_frame: 9}]", dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Failed);
  EXPECT_EQ(s.scan["fault"]["kind"], "device_error");
  EXPECT_EQ(s.scan["fault"]["device"], "pmt");
  EXPECT_EQ(s.scan["fault"]["slice"]["grid_index"], 9);
  EXPECT_EQ(s.scan["fault"]["retries"], 0);
  EXPECT_THAT(s.scan["reason"].get<std::string>(), HasSubstr("not connected"));
  EXPECT_EQ(StackReader(s.result.stack_path).info().size_z, 9);
}

TEST(FaultMatrix, StageDisconnectAbortsAtOnce) {
  pinhole::test::TempDir dir;
  const Scan s = run_with("[{kind: disconnect, device: stage, at_move: 4}]", dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Failed);
  EXPECT_EQ(s.scan["fault"]["kind"], "device_error");
  EXPECT_EQ(s.scan["fault"]["device"], "focus");
  EXPECT_EQ(s.scan["fault"]["retries"], 0);
}

TEST(FaultMatrix, LightPathDisconnectBeforeTheFirstFrameLeavesNoStackAndSaysSo) {
  pinhole::test::TempDir dir;
  const Scan s = run_with("[{kind: disconnect, device: light_path, at_configure: 0}]", dir);
  EXPECT_EQ(s.result.outcome.state, ScanState::Failed);
  EXPECT_EQ(s.scan["fault"]["device"], "lasers");
  EXPECT_EQ(s.scan["fault"]["slice"]["grid_index"], 0);
  EXPECT_EQ(s.scan["frames_acquired"], 0);
  EXPECT_FALSE(std::filesystem::exists(s.result.stack_path));
}

// ---- sinks ----------------------------------------------------------------------

// Takes `delay` per frame, or blocks until released.
class SlowSink final : public FrameSink {
 public:
  explicit SlowSink(std::chrono::milliseconds delay, bool block = false) : delay_(delay), block_(block) {}
  std::string name() const override { return "slow"; }
  void consume(const FramePtr&) override {
    std::unique_lock lock(mutex_);
    if (block_) released_.wait(lock, [&] { return released; });
    else std::this_thread::sleep_for(delay_);
  }
  void release() {
    std::lock_guard lock(mutex_);
    released = true;
    released_.notify_all();
  }

 private:
  std::chrono::milliseconds delay_;
  bool block_;
  std::mutex mutex_;
  std::condition_variable released_;
  bool released = false;
};

TEST(FaultMatrix, SlowSinkHoldsTheEngineBackAndLosesNothing) {
  pinhole::test::TempDir dir;
  ScanOptions options;
  // 50 ms a frame: slower than the simulator renders one even under the
  // sanitizers, so the bounded queue fills and the engine must wait.
  options.extra_sinks.push_back({std::make_shared<SlowSink>(std::chrono::milliseconds(50)), DeliveryPolicy::Lossless, 2});
  const Scan s = run_with("[]", dir, nullptr, options);
  EXPECT_EQ(s.result.outcome.state, ScanState::Completed) << s.result.outcome.reason;
  bool seen = false;
  for (const json& c : s.scan["counters"]) {
    if (c["sink"] != "slow") continue;
    seen = true;
    EXPECT_GT(c["waits"].get<int>(), 0);
    EXPECT_EQ(c["processed"], 38);
    EXPECT_EQ(c["dropped"], 0);
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(StackReader(s.result.stack_path).info().size_z, 38);
}

TEST(FaultMatrix, StalledSinkAbortsTheScanInsteadOfHangingIt) {
  pinhole::test::TempDir dir;
  auto stuck = std::make_shared<SlowSink>(std::chrono::milliseconds(0), true);
  ScanOptions options;
  options.sink_stall_timeout_s = 0.3;
  options.extra_sinks.push_back({stuck, DeliveryPolicy::Lossless, 2});
  std::thread releaser([&] {
    std::this_thread::sleep_for(std::chrono::seconds(2));  // after close() gave up waiting for it
    stuck->release();
  });
  const Scan s = run_with("[]", dir, nullptr, options);
  releaser.join();
  EXPECT_EQ(s.result.outcome.state, ScanState::Failed);
  EXPECT_EQ(s.scan["fault"]["kind"], "sink_failed");
  EXPECT_EQ(s.scan["fault"]["device"], "slow");
  EXPECT_THAT(s.scan["reason"].get<std::string>(), HasSubstr("stalled: took no frame for 0.3 s"));
  // The stack writer was not the stalled one: every frame it got (it is served first, so
  // also the one the stalled sink refused) is in a readable stack.
  const int written = s.scan["planes_written"];
  EXPECT_GE(written, s.scan["frames_acquired"].get<int>());
  EXPECT_GT(written, 0);
  EXPECT_EQ(StackReader(s.result.stack_path).info().size_z, written);
}

}  // namespace
