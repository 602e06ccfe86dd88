#include "pinhole/acquisition/engine/frame_bus.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include <gtest/gtest.h>

#include "pinhole/processing/disk_full.hpp"

using namespace pinhole::acquisition;

namespace {

class RecordingSink final : public FrameSink {
 public:
  // typed: fail with processing::DiskFull, else with a runtime_error that only says it.
  explicit RecordingSink(std::chrono::milliseconds delay = {}, int fail_at = -1, bool typed = false)
      : delay_(delay), fail_at_(fail_at), typed_(typed) {}
  std::string name() const override { return "recorder"; }
  void consume(const FramePtr& frame) override {
    std::this_thread::sleep_for(delay_);
    if (static_cast<int>(frame->meta.sequence) == fail_at_) {
      if (typed_) throw pinhole::processing::DiskFull("disk full");
      throw std::runtime_error("disk full");
    }
    std::lock_guard lock(mutex);
    seen.push_back(frame->meta.sequence);
  }
  void finish(ScanState s) override { final_state = s; }
  std::mutex mutex;
  std::vector<std::uint64_t> seen;
  ScanState final_state = ScanState::Running;

 private:
  std::chrono::milliseconds delay_;
  int fail_at_;
  bool typed_;
};

FramePtr frame(std::uint64_t sequence) {
  auto f = std::make_shared<pinhole::drivers::Frame>();
  f->meta.sequence = sequence;
  return f;
}

TEST(FrameBus, SlowLosslessSinkMakesThePublisherWaitAndLosesNothing) {
  FrameBus bus;
  auto slow = std::make_shared<RecordingSink>(std::chrono::milliseconds(2));
  bus.add_sink(slow, DeliveryPolicy::Lossless, 2);
  bus.start();
  for (std::uint64_t i = 0; i < 40; ++i) bus.publish(frame(i));
  bus.close(ScanState::Completed);
  ASSERT_EQ(slow->seen.size(), 40u);
  for (std::uint64_t i = 0; i < 40; ++i) EXPECT_EQ(slow->seen[i], i);
  const auto c = bus.counters().at(0);
  EXPECT_EQ(c.received, 40u);
  EXPECT_EQ(c.processed, 40u);
  EXPECT_EQ(c.dropped, 0u);
  EXPECT_GT(c.waits, 0u);  // the engine waited rather than dropped
  EXPECT_LE(c.queue_high_water, 2u);
  EXPECT_EQ(slow->final_state, ScanState::Completed);
}

TEST(FrameBus, PreviewSinkSkipsFramesAndCountsThem) {
  FrameBus bus;
  auto writer = std::make_shared<RecordingSink>();
  auto preview = std::make_shared<RecordingSink>(std::chrono::milliseconds(5));
  bus.add_sink(writer, DeliveryPolicy::Lossless, 64);
  bus.add_sink(preview, DeliveryPolicy::LatestOnly, 1);
  bus.start();
  for (std::uint64_t i = 0; i < 30; ++i) bus.publish(frame(i));
  bus.close(ScanState::Completed);
  const auto counters = bus.counters();
  EXPECT_EQ(counters[0].dropped, 0u);
  EXPECT_EQ(writer->seen.size(), 30u);
  EXPECT_GT(counters[1].dropped, 0u);
  EXPECT_EQ(counters[1].processed + counters[1].dropped, 30u);
  EXPECT_EQ(preview->seen.back(), 29u);  // the latest frame always gets through
}

TEST(FrameBus, FailedLosslessSinkStopsThePublisher) {
  FrameBus bus;
  auto failing = std::make_shared<RecordingSink>(std::chrono::milliseconds(0), 3);
  bus.add_sink(failing, DeliveryPolicy::Lossless, 1);
  bus.start();
  bool threw = false;
  try {
    for (std::uint64_t i = 0; i < 100; ++i) bus.publish(frame(i));
  } catch (const std::runtime_error& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find("disk full"), std::string::npos);
  }
  bus.close(ScanState::Failed);
  EXPECT_TRUE(threw);
  EXPECT_EQ(bus.counters()[0].error, "disk full");
  EXPECT_EQ(failing->final_state, ScanState::Failed);
}

// Whether a sink ran out of space is the type it threw, not its message.
TEST(FrameBus, ASinkOutOfSpaceIsToldByItsErrorsTypeNotItsWords) {
  for (const bool typed : {true, false}) {
    FrameBus bus;
    bus.add_sink(std::make_shared<RecordingSink>(std::chrono::milliseconds(0), 3, typed), DeliveryPolicy::Lossless, 1);
    bus.start();
    std::optional<bool> disk_full;
    try {
      for (std::uint64_t i = 0; i < 100; ++i) bus.publish(frame(i));
    } catch (const SinkFailure& e) {
      disk_full = e.disk_full();
    }
    bus.close(ScanState::Failed);
    ASSERT_TRUE(disk_full.has_value()) << "the publisher should have been stopped";
    EXPECT_EQ(*disk_full, typed);
    EXPECT_EQ(bus.counters()[0].disk_full, typed);
  }
}

}  // namespace

namespace {

// Blocks in consume() until released, like a consumer on a hung disk.
class StuckSink final : public FrameSink {
 public:
  std::string name() const override { return "stuck"; }
  void consume(const FramePtr&) override {
    std::unique_lock lock(mutex_);
    released_.wait(lock, [&] { return released_flag_; });
  }
  void release() {
    {
      std::lock_guard lock(mutex_);
      released_flag_ = true;
    }
    released_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable released_;
  bool released_flag_ = false;
};

TEST(FrameBus, StalledLosslessSinkFailsThePublisherAndCloseDoesNotHang) {
  FrameBus bus;
  bus.set_stall_timeout_s(0.2);
  auto writer = std::make_shared<RecordingSink>();
  auto stuck = std::make_shared<StuckSink>();
  bus.add_sink(writer, DeliveryPolicy::Lossless, 8);
  bus.add_sink(stuck, DeliveryPolicy::Lossless, 1);
  bus.start();
  std::uint64_t published = 0;
  try {
    for (; published < 10; ++published) bus.publish(frame(published));
    FAIL() << "a sink that never takes a frame must fail the publisher";
  } catch (const SinkFailure& e) {
    EXPECT_EQ(e.sink(), "stuck");
    EXPECT_NE(std::string(e.what()).find("stalled: took no frame for 0.2 s"), std::string::npos) << e.what();
  }
  bus.close(ScanState::Failed);  // gives up on the stuck worker instead of joining it forever
  EXPECT_EQ(writer->final_state, ScanState::Failed);
  EXPECT_EQ(writer->seen.size(), published + 1);  // the writer, served first, has the refused frame too
  stuck->release();  // the left-behind worker ends on its own
}

}  // namespace
