#include "pinhole/acquisition/daemon/event_stream.hpp"

#include <thread>

#include <gtest/gtest.h>

namespace pinhole::acquisition::daemon {
namespace {

using namespace std::chrono_literals;

TEST(EventStream, DeliversEventsFromACursorOn) {
  EventStream stream;
  stream.publish("slice", {{"n", 0}});
  stream.publish("slice", {{"n", 1}});
  const auto batch = stream.wait_from(1, 0ms);
  ASSERT_EQ(batch.events.size(), 1u);
  EXPECT_EQ(batch.events[0].sequence, 1u);
  EXPECT_EQ(batch.events[0].data["n"], 1);
  EXPECT_FALSE(batch.missed);
  EXPECT_FALSE(batch.closed);
}

TEST(EventStream, AWaitingFollowerWakesOnPublish) {
  EventStream stream;
  std::thread publisher([&] {
    std::this_thread::sleep_for(20ms);
    stream.publish("state", {{"state", "running"}});
  });
  const auto batch = stream.wait_from(0, 10s);
  publisher.join();
  ASSERT_EQ(batch.events.size(), 1u);
  EXPECT_EQ(batch.events[0].type, "state");
}

TEST(EventStream, TellsASlowFollowerWhatItMissed) {
  EventStream stream(4);
  for (int i = 0; i < 10; ++i) stream.publish("slice", {{"n", i}});
  const auto batch = stream.wait_from(0, 0ms);
  EXPECT_TRUE(batch.missed);
  ASSERT_EQ(batch.events.size(), 4u);
  EXPECT_EQ(batch.events.front().sequence, 6u);
}

TEST(EventStream, CloseEndsWaitsAndDropsLaterEvents) {
  EventStream stream;
  stream.publish("state", {{"state", "done"}});
  stream.close();
  stream.publish("slice", {});
  const auto batch = stream.wait_from(0, 10s);
  EXPECT_TRUE(batch.closed);
  EXPECT_EQ(batch.events.size(), 1u);
  EXPECT_TRUE(stream.wait_from(1, 10s).events.empty());
}

TEST(EventStream, FormatsServerSentEvents) {
  EXPECT_EQ(to_sse({3, "slice", {{"z_um", 1.5}}}), "id: 3\nevent: slice\ndata: {\"z_um\":1.5}\n\n");
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
