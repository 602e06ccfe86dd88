#include "measure/buffer_reserve.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <thread>
#include <vector>

namespace pinhole::processing::mc {
namespace {

struct Buffer {
  std::size_t bytes = 0;
  int id = 0;
};

std::vector<std::unique_ptr<Buffer>> buffers(std::initializer_list<std::size_t> sizes, int first_id = 0) {
  std::vector<std::unique_ptr<Buffer>> out;
  for (std::size_t s : sizes) out.push_back(std::make_unique<Buffer>(Buffer{s, first_id++}));
  return out;
}
std::size_t bytes_of(const Buffer& b) { return b.bytes; }

TEST(BufferReserve, KeepsWhatFitsAndFreesTheRest) {
  BufferReserve<Buffer> reserve(100);
  auto given = buffers({40, 50, 30, 10});
  given.insert(given.begin() + 1, nullptr);  // a slot already empty is passed over
  reserve.keep(given, bytes_of);
  EXPECT_TRUE(given.empty());
  EXPECT_EQ(reserve.bytes(), 100u);  // 40 + 50 + 10: the 30 did not fit after the 50
  std::vector<int> ids;
  while (auto b = reserve.take()) ids.push_back(b->id);
  EXPECT_EQ(ids, (std::vector<int>{3, 1, 0}));  // the last kept first
  EXPECT_EQ(reserve.bytes(), 0u);
  EXPECT_EQ(reserve.take(), nullptr);
}

TEST(BufferReserve, ABufferTakenMakesRoomForAnother) {
  BufferReserve<Buffer> reserve(60);
  auto first = buffers({60});
  reserve.keep(first, bytes_of);
  auto second = buffers({10}, 1);
  reserve.keep(second, bytes_of);
  EXPECT_EQ(reserve.bytes(), 60u);  // full: the 10 was freed
  auto taken = reserve.take();
  ASSERT_NE(taken, nullptr);
  EXPECT_EQ(taken->id, 0);
  auto third = buffers({10}, 2);
  reserve.keep(third, bytes_of);
  EXPECT_EQ(reserve.bytes(), 10u);
}

TEST(BufferReserve, MeasurersOnSeveralThreadsShareIt) {
  // Many threads giving and taking at once (the sanitizer builds check the
  // locking): nothing is lost or counted twice.
  BufferReserve<Buffer> reserve(1000);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&reserve, t] {
      for (int round = 0; round < 200; ++round) {
        std::vector<std::unique_ptr<Buffer>> mine;
        for (int i = 0; i < 3; ++i) {
          auto b = reserve.take();
          mine.push_back(b ? std::move(b) : std::make_unique<Buffer>(Buffer{10, t}));
        }
        reserve.keep(mine, bytes_of);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  const std::size_t kept = reserve.bytes();
  EXPECT_LE(kept, 120u);  // never more than the 12 buffers in use at once
  std::size_t counted = 0;
  while (auto b = reserve.take()) counted += b->bytes;
  EXPECT_EQ(counted, kept);
  EXPECT_EQ(reserve.bytes(), 0u);
}

}  // namespace
}  // namespace pinhole::processing::mc
