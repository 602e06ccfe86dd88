// Whole scans on the simulated instrument: backlash compensation seen in the
// stage read-back, and a cancelled scan leaving a readable stack and a report.
#include "pinhole/acquisition/engine/scan_runner.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>

#include <gtest/gtest.h>

#include "pinhole/acquisition/engine/measure_sink.hpp"
#include "pinhole/acquisition/engine/scan_recovery.hpp"
#include "pinhole/acquisition/engine/stack_writer_sink.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "collecting_sink.hpp"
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
  // No final result, so no lag to report; the wall time is still there.
  const auto& timings = result.report["scan"]["timings"];
  EXPECT_TRUE(timings["final_after_last_frame_ms"].is_null()) << timings.dump();
  EXPECT_TRUE(timings["final_after_channel_last_frame_ms"].empty()) << timings.dump();
  EXPECT_GT(timings["wall_s"].get<double>(), 0.0);
}

// scan.timings of a two-channel stack-sequential scan: each channel's lag runs from
// its own last frame; the scan's from the last frame of all to the last final result.
TEST(ScanRunner, TimingsGiveEachChannelsLagAndTheScans) {
  pinhole::test::TempDir dir;
  ScanPlan plan = load_plan(kConfig + "/scans/bead-layered-two-channel.yaml");
  ASSERT_EQ(plan.channels.size(), 2u);
  ASSERT_EQ(plan.order, ChannelOrder::StackSequential);
  plan.grid.slices = 40;  // the lowest 2 x 20: enough for the timings, a quarter of the time
  Instrument instrument = open_instrument_for(plan, default_registry());
  ScanOptions options;
  options.out_dir = dir.path();
  ScanControl control;
  const ScanResult result = run_scan(plan, instrument, options, control);
  ASSERT_EQ(result.outcome.state, ScanState::Completed) << result.outcome.reason;
  const auto& t = result.report["scan"]["timings"];
  const auto& per_channel = t["final_after_channel_last_frame_ms"];
  ASSERT_EQ(per_channel.size(), 2u) << t.dump();
  double worst = 0;
  for (const char* c : {"green", "red"}) {
    ASSERT_TRUE(per_channel[c].is_number()) << t.dump();
    EXPECT_GE(per_channel[c].get<double>(), 0.0) << c;
    worst = std::max(worst, per_channel[c].get<double>());
  }
  ASSERT_TRUE(t["final_after_last_frame_ms"].is_number()) << t.dump();
  const double lag = t["final_after_last_frame_ms"];
  EXPECT_GE(lag, 0.0);
  // Red is taken last (stack-sequential), so the scan's last frame is red's: the last
  // final result comes no earlier than red's, and at most the worst channel lag after it.
  EXPECT_GE(lag, per_channel["red"].get<double>());
  EXPECT_LE(lag, worst);
  EXPECT_LT(lag, t["wall_s"].get<double>() * 1e3);
}

// A dual-pass scan whose pass 1 is over the memory budget keeps it in a spill
// file until pass 2 (the budget is lowered here to take that path): the
// coarse and final results are the same bits as with pass 1 in memory, and
// nothing is left in the output directory but the stack and the report.
TEST(ScanRunner, APass1OverTheMemoryBudgetWaitsInASpillFileWithTheSameResults) {
  pinhole::test::TempDir dir;
  ScanPlan plan = dual_pass_quick(true);
  for (auto& c : plan.channels) c.measure = true;
  std::map<std::string, nlohmann::json> results;
  for (const char* run : {"memory", "spilled"}) {
    Instrument instrument = open_instrument_for(plan, default_registry());
    ScanOptions options;
    options.out_dir = dir.path() / run;
    if (std::string(run) == "spilled") options.multi_pass_held_in_memory_bytes = 0;
    ScanControl control;
    const ScanResult result = run_scan(plan, instrument, options, control);
    ASSERT_EQ(result.outcome.state, ScanState::Completed) << result.outcome.reason;
    const nlohmann::json measured = {result.report["objects"], result.report["small_objects"],
                                     result.report["settings"], result.report["scan"]["coarse"]};
    ASSERT_FALSE(result.report["objects"].empty());
    ASSERT_FALSE(result.report["scan"]["coarse"].empty());
    results[run] = measured;
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(options.out_dir)) {
      ++files;
      EXPECT_TRUE(entry.path() == result.stack_path || entry.path() == result.report_path) << entry.path();
    }
    EXPECT_EQ(files, 2);
  }
  EXPECT_EQ(results["memory"].dump(), results["spilled"].dump());
}

// A single pass with iso auto and gaussian-3d, as the engine measures it
// (a spill file in the output directory: smoothed as the frames come, the
// level's classes counted), against the same frames measured in memory:
// the same bits, for one thread and two.
TEST(ScanRunner, ASinglePassSmoothedAsItComesGivesTheBitsOfOneMeasuredInMemory) {
  pinhole::test::TempDir dir;
  ScanPlan plan = load_plan(kConfig + "/scans/bead-quick.yaml");  // auto, gaussian-3d, 38 frames
  for (auto& c : plan.channels) {
    c.blur_from_instrument_psf = false;
    c.measure_settings.blur_sigma_um = std::array<double, 3>{0.106, 0.106, 0.297};
  }
  Instrument instrument = open_instrument_for(plan, default_registry());
  auto keeper = std::make_shared<pinhole::test::CollectingSink>();
  ScanOptions options;
  options.out_dir = dir.path() / "scan";
  options.extra_sinks.push_back({keeper, DeliveryPolicy::Lossless, 64});
  ScanControl control;
  const ScanResult result = run_scan(plan, instrument, options, control);
  ASSERT_EQ(result.outcome.state, ScanState::Completed) << result.outcome.reason;
  ASSERT_EQ(keeper->frames.size(), 38u);
  for (int threads : {1, 2}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    for (auto& c : plan.channels) c.measure_settings.threads = threads;
    std::filesystem::create_directories(dir.path() / "spill");
    MeasureSink live(plan, 0, instrument.pixel_um, instrument.pixel_um, {}, dir.path() / "spill");
    MeasureSink in_memory(plan, 0, instrument.pixel_um, instrument.pixel_um);
    for (const FramePtr& f : keeper->frames) {
      live.consume(f);
      in_memory.consume(f);
    }
    const auto a = live.final_result(), b = in_memory.final_result();
    ASSERT_TRUE(a && b);
    ASSERT_EQ(a->objects.size(), b->objects.size());
    ASSERT_FALSE(a->objects.empty());
    EXPECT_EQ(std::memcmp(&a->iso, &b->iso, sizeof(double)), 0);
    for (std::size_t i = 0; i < a->objects.size(); ++i) {
      EXPECT_EQ(std::memcmp(&a->objects[i].volume_um3, &b->objects[i].volume_um3, sizeof(double)), 0) << i;
      EXPECT_EQ(std::memcmp(&a->objects[i].area_um2, &b->objects[i].area_um2, sizeof(double)), 0) << i;
    }
    EXPECT_TRUE(std::filesystem::is_empty(dir.path() / "spill"));  // the spill files are unlinked
  }
}

// The free space a scan asks for counts what its measurers spill: a single
// pass with iso auto keeps every frame until the last (1 byte a voxel here,
// mono8) and, with gaussian-3d, its smoothed slices as floats (4 more) and
// their rows' ranges (8 bytes a row); with a numeric iso nothing waits; a
// dual pass spills pass 1 only over the budget.
TEST(ScanRunner, TheSpaceAScanNeedsCountsTheMeasurersSpill) {
  ScanPlan plan = load_plan(kConfig + "/scans/bead-quick.yaml");  // 128 x 128 x 38, mono8, auto, gaussian-3d
  const std::uint64_t voxels = 128ull * 128 * 38;
  EXPECT_EQ(measure_spill_bytes(plan), voxels * (1 + 4) + 128ull * 38 * 8);
  plan.channels[0].measure_settings.prefilter = pinhole::processing::Prefilter::None;
  EXPECT_EQ(measure_spill_bytes(plan), voxels);
  const std::uint64_t with_spill = planned_scan_bytes(plan, 0.1);
  plan.channels[0].measure_settings.iso = 120;
  EXPECT_EQ(measure_spill_bytes(plan), 0u);
  EXPECT_EQ(planned_scan_bytes(plan, 0.1), with_spill - voxels);
  plan.channels[0].measure_settings.iso.reset();
  plan.channels[0].measure = false;
  EXPECT_EQ(measure_spill_bytes(plan), 0u);
  plan = dual_pass_quick(true);
  for (auto& c : plan.channels) c.measure = true;
  EXPECT_EQ(measure_spill_bytes(plan), 0u);  // pass 1 (19 frames) is held in memory
  EXPECT_EQ(measure_spill_bytes(plan, 0), 128ull * 128 * 19);
}

// A scan whose planned stack is over the classic-TIFF limit writes BigTIFF; the
// limit is lowered here so the quick dual-pass bead takes that path.
TEST(ScanRunner, AStackPlannedOverTheLimitIsWrittenAsBigTiffInZOrder) {
  pinhole::test::TempDir dir;
  const ScanPlan plan = dual_pass_quick(true);
  EXPECT_FALSE(plan_needs_bigtiff(plan));
  EXPECT_TRUE(plan_needs_bigtiff(plan, 1 << 18));  // 38 planes of 16 KiB: 608 KiB
  Instrument instrument = open_instrument_for(plan, default_registry());
  ScanOptions options;
  options.out_dir = dir.path();
  options.classic_tiff_limit_bytes = 1 << 18;
  ScanControl control;
  const ScanResult result = run_scan(plan, instrument, options, control);
  ASSERT_EQ(result.outcome.state, ScanState::Completed) << result.outcome.reason;
  EXPECT_EQ(result.report["scan"]["stack_bigtiff"], true);
  StackReader reader(result.stack_path);
  EXPECT_TRUE(reader.info().bigtiff);
  ASSERT_EQ(reader.info().size_z, 38);
  for (int z = 1; z < 38; ++z) EXPECT_GT(*reader.info().plane_position_z_um(0, z), *reader.info().plane_position_z_um(0, z - 1));
  EXPECT_DOUBLE_EQ(*reader.info().voxel_um.x, instrument.pixel_um);
  EXPECT_DOUBLE_EQ(*reader.info().voxel_um.z, plan.grid.step_um);
}

// The real limit: a plan of 2 channels x 300 slices of 2048 x 2048 x 16 bit (5 GiB)
// opens its stack as BigTIFF; nothing is written but the header.
TEST(ScanRunner, APlanOver4GiBOpensItsStackAsBigTiff) {
  pinhole::test::TempDir dir;
  ScanPlan plan = load_plan(kConfig + "/scans/bead-layered-two-channel.yaml");
  plan.grid.slices = 300;
  for (auto& c : plan.channels) {
    c.detector.roi = {0, 0, 2048, 2048};
    c.detector.format = pinhole::drivers::PixelFormat::Mono16;
  }
  ASSERT_EQ(plan.channels.size(), 2u);
  EXPECT_TRUE(plan_needs_bigtiff(plan));
  StackWriterSink writer(dir.path() / "big.ome.tif", plan, 0.1946);
  EXPECT_TRUE(writer.bigtiff());
  plan.grid.slices = 200;  // 3.4 GiB: classic
  EXPECT_FALSE(plan_needs_bigtiff(plan));
}

TEST(ScanRunner, AnUnfinishedBigTiffScanIsRecovered) {
  pinhole::test::TempDir dir;
  const ScanPlan plan = dual_pass_quick(true);
  const auto stack = dir.path() / "bead-quick.ome.tif";
  OmeTiffWriterOptions options;
  options.classic_limit_bytes = 1 << 18;
  std::vector<std::vector<std::uint8_t>> taken;
  {
    StackWriterSink writer(stack, plan, 0.1946, options);
    ASSERT_TRUE(writer.bigtiff());
    for (int z = 0; z < 38; z += 2) {  // pass 1 and the first slices of pass 2; then the process "dies"
      auto f = std::make_shared<pinhole::drivers::Frame>();
      f->width = f->height = 128;
      f->pixels.assign(128 * 128, static_cast<std::uint8_t>(z));
      f->meta.grid_index = z;
      f->meta.channel = "red";
      f->meta.z_readback_um = 0.5 * z;
      writer.consume(f);
    }
  }  // no finish(): NAME.ome.tif.partial is all there is
  ASSERT_TRUE(std::filesystem::exists(dir.path() / "bead-quick.ome.tif.partial"));
  const RecoveredScan r = recover_scan(dir.path() / "bead-quick.ome.tif.partial");
  EXPECT_EQ(r.stack.planes_recovered, 19);
  EXPECT_TRUE(r.stack.stack.bigtiff);
  EXPECT_EQ(r.report["recovery"]["stack_bigtiff"], true);
  StackReader reader(stack);
  EXPECT_TRUE(reader.info().bigtiff);
  EXPECT_EQ(reader.info().size_z, 1);  // no two adjacent grid positions: the rest is set aside, kept
  EXPECT_EQ(reader.read_plane(0, 0).pixels, std::vector<std::uint8_t>(128 * 128, 0));
}

}  // namespace
