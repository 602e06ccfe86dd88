#include "pinhole/acquisition/daemon/frame_previews.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace pinhole::acquisition::daemon {
namespace {

using std::chrono::milliseconds;

FramePtr frame_of(const std::string& channel, int grid_index) {
  auto frame = std::make_shared<drivers::Frame>();
  frame->width = 2;
  frame->height = 2;
  frame->format = drivers::PixelFormat::Mono8;
  frame->pixels.assign(4, static_cast<std::uint8_t>(grid_index));
  frame->meta.channel = channel;
  frame->meta.grid_index = grid_index;
  return frame;
}

// An encoder that counts its calls and names the frame it encoded.
struct CountingEncoder {
  std::shared_ptr<std::atomic<int>> calls = std::make_shared<std::atomic<int>>(0);
  FramePreviews::Encoder encoder() const {
    return [calls = calls](const drivers::Frame& f) {
      ++*calls;
      return f.meta.channel + ":" + std::to_string(f.meta.grid_index);
    };
  }
};

TEST(FramePreviews, AFrameIsEncodedOnceForEveryClient) {
  CountingEncoder counter;
  FramePreviews previews(milliseconds(0), counter.encoder());
  const FramePtr frame = frame_of("red", 3);
  for (int client = 0; client < 20; ++client) {
    const auto preview = previews.get("scan-1", frame);
    EXPECT_EQ(*preview.png, "red:3");
    EXPECT_EQ(preview.frame, frame);
  }
  EXPECT_EQ(*counter.calls, 1);
}

TEST(FramePreviews, WithinTheIntervalANewerFrameWaitsAndTheOlderOneIsServed) {
  CountingEncoder counter;
  FramePreviews previews(milliseconds(60000), counter.encoder());
  EXPECT_EQ(*previews.get("scan-1", frame_of("red", 0)).png, "red:0");
  for (int i = 1; i < 50; ++i) {
    const auto preview = previews.get("scan-1", frame_of("red", i));
    EXPECT_EQ(*preview.png, "red:0");
    EXPECT_EQ(preview.frame->meta.grid_index, 0) << "the headers name the frame the PNG shows";
  }
  EXPECT_EQ(*counter.calls, 1);
  // Channels have intervals of their own.
  EXPECT_EQ(*previews.get("scan-1", frame_of("green", 7)).png, "green:7");
  EXPECT_EQ(*counter.calls, 2);
}

TEST(FramePreviews, AfterTheIntervalTheNewestFrameIsEncoded) {
  CountingEncoder counter;
  FramePreviews previews(milliseconds(20), counter.encoder());
  EXPECT_EQ(*previews.get("scan-1", frame_of("red", 0)).png, "red:0");
  std::this_thread::sleep_for(milliseconds(40));
  EXPECT_EQ(*previews.get("scan-1", frame_of("red", 5)).png, "red:5");
  EXPECT_EQ(*counter.calls, 2);
}

TEST(FramePreviews, AnotherScansFrameIsNeverServed) {
  CountingEncoder counter;
  FramePreviews previews(milliseconds(60000), counter.encoder());
  EXPECT_EQ(*previews.get("scan-1", frame_of("red", 9)).png, "red:9");
  EXPECT_EQ(*previews.get("scan-2", frame_of("red", 0)).png, "red:0");
  EXPECT_EQ(*counter.calls, 2);
}

TEST(FramePreviews, ClientsAskingAtOnceShareOneEncoding) {
  CountingEncoder counter;
  FramePreviews previews(milliseconds(60000), counter.encoder());
  const FramePtr frame = frame_of("red", 1);
  std::vector<std::thread> clients;
  std::atomic<int> right{0};
  for (int i = 0; i < 8; ++i) {
    clients.emplace_back([&] {
      if (*previews.get("scan-1", frame).png == "red:1") ++right;
    });
  }
  for (auto& c : clients) c.join();
  EXPECT_EQ(right, 8);
  EXPECT_EQ(*counter.calls, 1);
}

}  // namespace
}  // namespace pinhole::acquisition::daemon
