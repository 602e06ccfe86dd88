// Frame averaging: the combination of one z's frames, and what averaging does
// to a simulated scan's noise and to the plan's frame count and duration.
#include "pinhole/acquisition/engine/frame_averaging.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "collecting_sink.hpp"
#include "pinhole/acquisition/engine/scan_runner.hpp"
#include "pinhole/acquisition/plan/schedule.hpp"
#include "temp_file.hpp"

using namespace pinhole::acquisition;
using pinhole::drivers::Frame;
using pinhole::drivers::PixelFormat;

namespace {

const std::string kConfig = std::string(PINHOLE_SOURCE_DIR) + "/config";

Frame frame8(std::vector<std::uint8_t> values) {
  Frame f;
  f.width = static_cast<std::uint32_t>(values.size());
  f.height = 1;
  f.format = PixelFormat::Mono8;
  f.pixels = std::move(values);
  return f;
}

Frame frame16(const std::vector<std::uint16_t>& values) {
  Frame f;
  f.width = static_cast<std::uint32_t>(values.size());
  f.height = 1;
  f.format = PixelFormat::Mono16;
  f.pixels.resize(2 * values.size());
  std::memcpy(f.pixels.data(), values.data(), f.pixels.size());
  return f;
}

TEST(CombineFrames, MeanRoundsToTheNearestGreyLevel) {
  Frame first = frame8({1, 0, 10, 255});
  combine_frames(first, {frame8({2, 0, 11, 255}), frame8({2, 1, 11, 254})}, false);
  // (1+2+2)/3 = 1.67 -> 2, 1/3 -> 0, 32/3 = 10.67 -> 11, 764/3 = 254.67 -> 255
  EXPECT_EQ(first.pixels, (std::vector<std::uint8_t>{2, 0, 11, 255}));
}

TEST(CombineFrames, SumClipsAtTheFormatsMaximum) {
  Frame eight = frame8({100, 200});
  combine_frames(eight, {frame8({100, 200})}, true);
  EXPECT_EQ(eight.pixels, (std::vector<std::uint8_t>{200, 255}));
  Frame wide = frame16({30000, 40000});
  combine_frames(wide, {frame16({30000, 40000})}, true);
  EXPECT_EQ(wide.value(0, 0), 60000);
  EXPECT_EQ(wide.value(1, 0), 65535);
}

TEST(CombineFrames, RefusesFramesOfAnotherSizeOrFormat) {
  Frame first = frame8({1, 2});
  EXPECT_THROW(combine_frames(first, {frame8({1, 2, 3})}, false), std::invalid_argument);
  EXPECT_THROW(combine_frames(first, {frame16({1, 2})}, false), std::invalid_argument);
}

// The mean and standard deviation of a 12 x 12 patch at the frame's centre.
struct PatchStats {
  double mean = 0, sd = 0;
};
PatchStats centre_patch(const Frame& f) {
  double s = 0, s2 = 0;
  int n = 0;
  for (std::uint32_t y = f.height / 2 - 6; y < f.height / 2 + 6; ++y) {
    for (std::uint32_t x = f.width / 2 - 6; x < f.width / 2 + 6; ++x, ++n) {
      s += f.value(x, y);
      s2 += double(f.value(x, y)) * f.value(x, y);
    }
  }
  const double mean = s / n;
  return {mean, std::sqrt(s2 / n - mean * mean)};
}

// The middle slice of the quick bead scan, unmeasured, with `frames` averaged.
PatchStats middle_slice(int frames, pinhole::test::TempDir& dir) {
  ScanPlan plan = load_plan(kConfig + "/scans/bead-quick.yaml");
  for (auto& c : plan.channels) {
    c.measure = false;
    c.averaging.frames = frames;
  }
  Instrument instrument = open_instrument_for(plan, default_registry());
  auto sink = std::make_shared<pinhole::test::CollectingSink>();
  ScanOptions options;
  options.out_dir = dir.path() / std::to_string(frames);
  options.extra_sinks.push_back({sink, DeliveryPolicy::Lossless, 64});
  ScanControl control;
  const ScanResult result = run_scan(plan, instrument, options, control);
  EXPECT_EQ(result.outcome.state, ScanState::Completed) << result.outcome.reason;
  EXPECT_EQ(static_cast<int>(sink->frames.size()),
            plan.grid.slices);  // one plane per z, not one per frame
  for (const auto& f : sink->frames) {
    if (f->meta.grid_index == plan.grid.slices / 2) return centre_patch(*f);
  }
  ADD_FAILURE() << "no middle slice";
  return {};
}

TEST(FrameAveraging, FourFramesHalveTheShotNoiseAndKeepTheSignal) {
  pinhole::test::TempDir dir;
  const PatchStats one = middle_slice(1, dir), four = middle_slice(4, dir);
  ASSERT_GT(one.mean, 100.0) << "the patch should lie inside the bead";
  EXPECT_NEAR(four.mean / one.mean, 1.0, 0.03);
  // sqrt(1/4) = 0.5, with the rounding's 1/12 grey level^2 and the patch's
  // sampling noise (144 pixels: about 6 % on each sd).
  EXPECT_NEAR(four.sd / one.sd, 0.5, 0.1);
}

TEST(FrameAveraging, ThePlanCountsEveryFrameAndItsTime) {
  ScanPlan plan = load_plan(kConfig + "/scans/bead-quick.yaml");
  const std::vector<ScheduleStep> schedule = build_schedule(plan);
  const ScheduleEstimate one = estimate(plan, schedule);
  for (auto& c : plan.channels) c.averaging.frames = 3;
  const ScheduleEstimate three = estimate(plan, schedule);
  EXPECT_EQ(three.frames, 3 * one.frames);
  EXPECT_EQ(three.planes, one.planes);
  EXPECT_EQ(three.data_bytes, one.data_bytes);
  EXPECT_GT(three.duration_s, 2.5 * one.duration_s);
}

}  // namespace
