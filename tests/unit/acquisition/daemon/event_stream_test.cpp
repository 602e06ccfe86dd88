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


TEST(EventStream, TextFromACursorIsTheEventsAsServerSentEventsMadeOnce) {
  EventStream stream(2);
  stream.publish("slice", {{"n", 0}});
  stream.publish("slice", {{"n", 1}});
  const auto text = stream.text_from(1);
  EXPECT_EQ(text.sse, to_sse({1, "slice", {{"n", 1}}}));
  EXPECT_EQ(text.next, 2u);
  EXPECT_FALSE(text.missed);
  EXPECT_TRUE(stream.text_from(2).sse.empty());
  EXPECT_EQ(stream.text_from(2).next, 2u);
  stream.publish("slice", {{"n", 2}});  // only the newest two are kept
  const auto late = stream.text_from(0);
  EXPECT_TRUE(late.missed);
  EXPECT_EQ(late.sse, to_sse({1, "slice", {{"n", 1}}}) + to_sse({2, "slice", {{"n", 2}}}));
  EXPECT_EQ(late.next, 3u);
  stream.close();
  EXPECT_TRUE(stream.text_from(3).closed);
}

TEST(EventStream, AWakerIsCalledOnceWhenTheStreamMovesPastItsCursor) {
  EventStream stream;
  int woken = 0;
  stream.wake_when_past(0, [&] { ++woken; });
  EXPECT_EQ(woken, 0);
  stream.publish("slice", {{"n", 0}});
  EXPECT_EQ(woken, 1);
  stream.publish("slice", {{"n", 1}});
  EXPECT_EQ(woken, 1);  // once
  stream.wake_when_past(1, [&] { ++woken; });  // already past: at once
  EXPECT_EQ(woken, 2);
  stream.wake_when_past(2, [&] { ++woken; });
  stream.close();
  EXPECT_EQ(woken, 3);
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
