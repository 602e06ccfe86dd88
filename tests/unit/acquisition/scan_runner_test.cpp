// Whole scans on the simulated instrument: backlash compensation seen in the
// stage read-back, and a cancelled scan leaving a readable stack and a report.
#include "pinhole/acquisition/engine/scan_runner.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include <gtest/gtest.h>

#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

class ReadbackSink final : public FrameSink {
 public:
  std::string name() const override { return "readback"; }
  void consume(const FramePtr& f) override {
    std::lock_guard lock(mutex);
    errors_by_pass[f->meta.pass].push_back(std::abs(f->meta.z_readback_um - f->meta.z_commanded_um));
  }
  double worst(int pass) {
    std::lock_guard lock(mutex);
    const auto& e = errors_by_pass[pass];
    return e.empty() ? 0.0 : *std::max_element(e.begin(), e.end());
  }
  std::mutex mutex;
  std::map<int, std::vector<double>> errors_by_pass;
};

// The quick bead plan as two interleaved passes: pass 2 starts with a move down.
ScanPlan dual_pass_quick(bool compensate) {
  ScanPlan plan = load_plan(kConfig + "/scans/bead-quick.yaml");
  plan.passes.count = 2;
  plan.settle = {5.0, 0.0, 1000.0};  // settle by time only, so the error is seen, not waited out
  plan.backlash = {compensate, 1.0};
  for (auto& c : plan.channels) c.measure = false;
  return plan;
}

double worst_pass2_error(bool compensate, pinhole::test::TempDir& dir) {
  const ScanPlan plan = dual_pass_quick(compensate);
  Instrument instrument = open_instrument_for(plan, default_registry());
  auto sink = std::make_shared<ReadbackSink>();
  ScanOptions options;
  options.out_dir = dir.path() / (compensate ? "on" : "off");
  options.extra_sinks.push_back({sink, DeliveryPolicy::Lossless, 64});
  ScanControl control;
  const ScanResult result = run_scan(plan, instrument, options, control);
  EXPECT_EQ(result.outcome.state, ScanState::Completed) << result.outcome.reason;
  return sink->worst(1);
}

TEST(ScanRunner, BacklashCompensationKeepsTheReadBackWithinTolerance) {
  // config/hardware/sim.yaml: backlash 0.02 um, position noise 0.002 um, encoder 0.001 um.
  constexpr double kToleranceUm = 0.012;
  pinhole::test::TempDir dir;
  const double off = worst_pass2_error(false, dir);
  const double on = worst_pass2_error(true, dir);
  EXPECT_GT(off, kToleranceUm) << "without compensation the reversal should show in the read-back";
  EXPECT_LT(on, kToleranceUm);
}

TEST(ScanRunner, CancelledScanLeavesAReadableStackAndSaysSo) {
  pinhole::test::TempDir dir;
  ScanPlan plan = load_plan(kConfig + "/scans/bead-quick.yaml");
  Instrument instrument = open_instrument_for(plan, default_registry());
  ScanControl control;
  ScanOptions options;
  options.out_dir = dir.path();
  options.on_progress = [&](const ScanProgress& p) {
    if (p.frames_done == 12) control.cancel = true;
  };
  const ScanResult result = run_scan(plan, instrument, options, control);
  EXPECT_EQ(result.outcome.state, ScanState::Cancelled);
  EXPECT_EQ(result.report["scan"]["state"], "cancelled");
  EXPECT_EQ(result.report["scan"]["reason"], "cancelled by request");
  const int taken = result.outcome.frames_published;
  EXPECT_GE(taken, 12);
  EXPECT_LT(taken, 38);
  StackReader reader(result.stack_path);
  EXPECT_EQ(reader.info().size_z, taken);  // one pass, in order: every slice taken is in the stack
  EXPECT_TRUE(reader.info().marked_incomplete);
  for (int z = 0; z < reader.info().size_z; ++z) EXPECT_EQ(reader.read_plane(0, z).pixels.size(), 128u * 128u);
}

}  // namespace
