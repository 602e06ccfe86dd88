#include "runtime/buffer_reserve.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <thread>
#include <vector>

namespace pinhole::processing::runtime {
namespace {

struct Buffer {
  int id = 0;
};

std::unique_ptr<Buffer> buffer(int id) { return std::make_unique<Buffer>(Buffer{id}); }

TEST(BufferReserve, KeepsWhatFitsAndFreesTheRest) {
  BufferReserve<Buffer> reserve(100);
  reserve.keep(0, buffer(0), 40);
  reserve.keep(0, nullptr, 10);  // nothing to keep
  reserve.keep(0, buffer(1), 50);
  reserve.keep(0, buffer(2), 30);  // does not fit after the 50: freed
  reserve.keep(0, buffer(3), 10);
  EXPECT_EQ(reserve.bytes(0), 100u);
  std::vector<int> ids;
  while (auto b = reserve.take(0)) ids.push_back(b->id);
  EXPECT_EQ(ids, (std::vector<int>{3, 1, 0}));  // the last kept first: the warmest
  EXPECT_EQ(reserve.bytes(0), 0u);
}

TEST(BufferReserve, EachSlotKeepsItsOwn) {
  BufferReserve<Buffer> reserve(60);
  reserve.keep(1, buffer(10), 60);
  reserve.keep(2, buffer(20), 60);  // a full slot 1 leaves slot 2 room
  reserve.keep(1, buffer(11), 10);  // slot 1 full: freed
  EXPECT_EQ(reserve.bytes(1), 60u);
  EXPECT_EQ(reserve.bytes(2), 60u);
  EXPECT_EQ(reserve.take(0), nullptr);
  auto from_2 = reserve.take(2);
  ASSERT_NE(from_2, nullptr);
  EXPECT_EQ(from_2->id, 20);
  EXPECT_EQ(reserve.take(2), nullptr);
  // A slot beyond the table shares one within it.
  reserve.keep(1 + BufferReserve<Buffer>::kSlots, buffer(12), 0);
  EXPECT_EQ(reserve.take(1)->id, 12);
  EXPECT_EQ(reserve.take(1)->id, 10);
}

TEST(BufferReserve, ThreadsTakeAndKeepAtOnce) {
  // Threads taking from and giving to each other's slots at once (the
  // sanitizer builds check the locking): the count stays true.
  BufferReserve<Buffer> reserve(1000);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&reserve, t] {
      for (int round = 0; round < 500; ++round) {
        std::vector<std::unique_ptr<Buffer>> mine;
        for (int i = 0; i < 3; ++i) {
          auto b = reserve.take(t % 2);
          mine.push_back(b ? std::move(b) : buffer(t));
        }
        for (auto& b : mine) reserve.keep((t + round) % 2, std::move(b), 10);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int slot : {0, 1}) {
    const std::size_t kept = reserve.bytes(slot);
    EXPECT_LE(kept, 1000u);
    std::size_t counted = 0;
    while (reserve.take(slot)) counted += 10;
    EXPECT_EQ(counted, kept);
  }
}

}  // namespace
}  // namespace pinhole::processing::runtime
