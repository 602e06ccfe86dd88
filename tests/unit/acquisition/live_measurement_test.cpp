// Live numbers of a scan: the provisional measurement at a level estimated
// from the slices seen so far, and the scan's final numbers, which must be
// the same bits whether live numbers are asked for or not.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "collecting_sink.hpp"
#include "pinhole/acquisition/engine/live_measurement_sink.hpp"
#include "pinhole/acquisition/engine/provisional_measurer.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

ScanPlan quick_plan(int passes) {
  ScanPlan plan = load_plan(kConfig + "/scans/bead-quick.yaml");
  plan.passes.count = passes;
  return plan;
}

struct Scanned {
  ScanResult result;
  std::vector<FramePtr> frames;
  std::vector<LiveMeasurement> live;
  double pixel_um = 0;
};

// Pauses the scan at a slice of pass 1 until live numbers came (or a minute
// passed): the provisional measurement runs beside the scan, and a scan that
// runs fast beside it (a sanitizer build, a busy machine) could end before
// its first numbers, leaving the order of provisional and final untested.
class PauseUntilLive final : public FrameSink {
 public:
  PauseUntilLive(int pass_slice, ScanControl& control, const std::atomic<bool>& live_seen)
      : pass_slice_(pass_slice), control_(control), live_seen_(live_seen) {}
  ~PauseUntilLive() override {
    if (watchdog_.joinable()) watchdog_.join();
  }
  std::string name() const override { return "pause-until-live"; }
  void consume(const FramePtr& frame) override {
    if (frame->meta.pass != 0 || frame->meta.pass_slice != pass_slice_ || live_seen_) return;
    control_.pause = true;
    watchdog_ = std::thread([this] {
      for (int i = 0; i < 600 && control_.pause && !live_seen_; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      control_.pause = false;
    });
  }

 private:
  int pass_slice_;
  ScanControl& control_;
  const std::atomic<bool>& live_seen_;
  std::thread watchdog_;
};

Scanned scan(const ScanPlan& plan, const std::filesystem::path& out, bool live,
             double interval_s = 0.05) {
  Instrument instrument = open_instrument_for(plan, default_registry());
  auto frames = std::make_shared<pinhole::test::CollectingSink>();
  auto mutex = std::make_shared<std::mutex>();
  Scanned s;
  s.pixel_um = instrument.pixel_um;
  ScanControl control;
  std::atomic<bool> live_seen{false};
  ScanOptions options;
  options.out_dir = out;
  options.extra_sinks.push_back({frames, DeliveryPolicy::Lossless, 256});
  if (live) {
    options.live.interval_s = interval_s;
    options.live.cpu_fraction = 1.0;
    options.live.idle_priority = false;
    options.on_live = [&s, &live_seen, mutex](const LiveMeasurement& m) {
      std::lock_guard lock(*mutex);
      s.live.push_back(m);
      live_seen = true;
    };
    const int pass_one_slices = (plan.grid.slices + plan.passes.count - 1) / plan.passes.count;
    options.extra_sinks.push_back(
        {std::make_shared<PauseUntilLive>(pass_one_slices / 2, control, live_seen),
         DeliveryPolicy::Lossless, 256});
  }
  s.result = run_scan(plan, instrument, options, control);
  s.frames = frames->frames;
  return s;
}

double largest_volume(const std::vector<pinhole::processing::ObjectMeasurement>& objects) {
  double v = 0;
  for (const auto& o : objects) v = std::max(v, o.enclosed_volume_um3);
  return v;
}

}  // namespace

TEST(LiveMeasurement, FinalNumbersAreTheSameBitsWithLiveNumbersOn) {
  pinhole::test::TempDir dir;
  for (int passes : {1, 2}) {
    SCOPED_TRACE(passes);
    const ScanPlan plan = quick_plan(passes);
    const Scanned off = scan(plan, dir.path() / ("off" + std::to_string(passes)), false);
    const Scanned on = scan(plan, dir.path() / ("on" + std::to_string(passes)), true);
    ASSERT_EQ(off.result.outcome.state, ScanState::Completed) << off.result.outcome.reason;
    ASSERT_EQ(on.result.outcome.state, ScanState::Completed) << on.result.outcome.reason;
    ASSERT_FALSE(off.result.report["objects"].empty());
    // dump() prints doubles to the last bit (round-trip precision).
    EXPECT_EQ(off.result.report["objects"].dump(), on.result.report["objects"].dump());
    EXPECT_EQ(off.result.report["settings"].dump(), on.result.report["settings"].dump());
    // Provisional numbers come first, numbers at the final level after them, never the other way.
    ASSERT_FALSE(on.live.empty());
    EXPECT_TRUE(on.live.front().provisional) << "the scan waited in pass 1 for provisional numbers";
    bool final_level = false;
    for (const LiveMeasurement& m : on.live) {
      EXPECT_FALSE(final_level && m.provisional);
      final_level = final_level || !m.provisional;
    }
  }
}

// No interval asks for numbers as often as they change: the provisional
// measurement still gets its steps between them.
TEST(LiveMeasurement, ProvisionalNumbersComeWithNoIntervalAsked) {
  pinhole::test::TempDir dir;
  const Scanned on = scan(quick_plan(2), dir.path(), true, 0.0);
  ASSERT_EQ(on.result.outcome.state, ScanState::Completed) << on.result.outcome.reason;
  ASSERT_FALSE(on.live.empty());
  EXPECT_TRUE(on.live.front().provisional);
}

// Every frame of pass 1 at once, then none (a scan paused there): the
// provisional measurement goes on between one send and the next, within its
// budget, until every slice seen is measured, though no frame wakes it.
TEST(LiveMeasurement, ProvisionalMeasurementCatchesUpWhenNoMoreFramesCome) {
  pinhole::test::TempDir dir;
  const ScanPlan plan = load_plan(kConfig + "/scans/bead-dual-pass.yaml");
  const Scanned s = scan(plan, dir.path(), false);
  ASSERT_EQ(s.result.outcome.state, ScanState::Completed) << s.result.outcome.reason;
  const double final_volume = s.result.report["objects"][0]["enclosed_volume_um3"].get<double>();
  const MeasureSink never_fed(plan, 0, s.pixel_um, s.pixel_um);  // its level stays unknown
  std::mutex mutex;
  std::vector<LiveMeasurement> live;
  LiveOptions options;  // the default budget, which work without a pause spends
  options.interval_s = 0.05;
  options.idle_priority = false;
  LiveMeasurementSink sink(
      plan, 0, s.pixel_um, s.pixel_um, never_fed,
      [&](const LiveMeasurement& m) {
        std::lock_guard lock(mutex);
        live.push_back(m);
      },
      options);
  int pass_one = 0;
  for (const FramePtr& f : s.frames) {
    if (f->meta.pass != 0) continue;
    sink.consume(f);
    ++pass_one;
  }
  const auto caught_up = [&] {
    std::lock_guard lock(mutex);
    return !live.empty() && live.back().slices_seen == pass_one &&
           live.back().slabs_measured == live.back().slabs_total;
  };
  for (int i = 0; i < 1200 && !caught_up(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  sink.finish(ScanState::Cancelled);
  ASSERT_TRUE(caught_up()) << "provisional numbers stopped at "
                           << (live.empty() ? 0 : live.back().slabs_measured) << " slabs";
  EXPECT_TRUE(live.back().provisional);
  EXPECT_NEAR(largest_volume(live.back().objects), final_volume, 0.03 * final_volume);
}

TEST(LiveMeasurement, ProvisionalLevelMeasuresTheBeadFromPartOfTheSlices) {
  pinhole::test::TempDir dir;
  const ScanPlan plan = quick_plan(1);
  const Scanned s = scan(plan, dir.path(), false);
  ASSERT_EQ(s.result.outcome.state, ScanState::Completed);
  const double final_volume = s.result.report["objects"][0]["enclosed_volume_um3"].get<double>();

  ProvisionalMeasurer provisional(
      MeasureSink::grid_of(plan, s.pixel_um, s.pixel_um, plan.grid.slices),
      live_measure_settings(plan, 0), 1);
  EXPECT_FALSE(provisional.result()) << "no level before any slice";
  // Through the middle of the bead: objects, still open at the top.
  const std::size_t half = s.frames.size() / 2;
  for (std::size_t i = 0; i < half; ++i) provisional.add(s.frames[i]);
  while (provisional.step()) {
  }
  const auto partial = provisional.result();
  ASSERT_TRUE(partial);
  ASSERT_FALSE(partial->objects.empty());
  EXPECT_FALSE(partial->objects.front().closed);
  EXPECT_LT(largest_volume(partial->objects), final_volume);
  // Every slice: the level from all of them is the scan's, so the bead's
  // volume comes close to the final one (the final level also knows the PSF's reach).
  for (std::size_t i = half; i < s.frames.size(); ++i) provisional.add(s.frames[i]);
  while (provisional.step()) {
  }
  const auto all = provisional.result();
  ASSERT_TRUE(all);
  ASSERT_FALSE(all->objects.empty());
  EXPECT_TRUE(all->objects.front().closed);
  EXPECT_NEAR(largest_volume(all->objects), final_volume, 0.03 * final_volume);
  EXPECT_EQ(provisional.slices_seen(), plan.grid.slices);
}
