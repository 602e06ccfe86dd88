#include "runtime/worker_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

namespace pinhole::processing::runtime {
namespace {

TEST(WorkerPool, ACallerWithoutThreadsRunsTheOldestTaskItself) {
  WorkerPool pool(0);
  std::vector<int> ran;
  auto first = pool.run([&] { ran.push_back(1); });
  auto second = pool.run([&] { ran.push_back(2); });
  EXPECT_FALSE(first->ready());
  EXPECT_TRUE(pool.run_one());
  EXPECT_TRUE(first->ready());
  EXPECT_FALSE(second->ready());
  EXPECT_TRUE(pool.run_one());
  EXPECT_FALSE(pool.run_one());  // none left
  EXPECT_EQ(ran, (std::vector<int>{1, 2}));
  second->get();
}

TEST(WorkerPool, ATasksExceptionReachesWhoeverWaitsForIt) {
  WorkerPool pool(1);
  auto failing = pool.run([] { throw std::runtime_error("slab 7"); });
  auto fine = pool.run([] {});
  try {
    failing->get();
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "slab 7");
  }
  fine->get();  // the pool's thread lived on
  EXPECT_TRUE(failing->ready());
}

TEST(WorkerPool, WaitReturnsOnceAnotherThreadRanTheTask) {
  WorkerPool pool(2);
  std::atomic<int> count{0};
  std::vector<std::shared_ptr<const TaskDone>> done;
  for (int i = 0; i < 200; ++i) done.push_back(pool.run([&] { count.fetch_add(1); }));
  for (const auto& d : done) d->wait();
  EXPECT_EQ(count.load(), 200);
}

TEST(WorkerPool, EachThreadKnowsItsSlot) {
  EXPECT_EQ(WorkerPool::thread_slot(), 0);  // not a pool's
  WorkerPool pool(3);
  std::atomic<int> seen[4] = {};
  std::vector<std::shared_ptr<const TaskDone>> done;
  for (int i = 0; i < 64; ++i) {
    done.push_back(pool.run([&] {
      const int slot = WorkerPool::thread_slot();
      if (slot >= 0 && slot < 4) seen[slot].fetch_add(1);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }));
  }
  while (pool.run_one()) {
  }
  for (const auto& d : done) d->wait();
  int total = 0;
  for (auto& s : seen) total += s.load();
  EXPECT_EQ(total, 64);  // every slot in [0, 3]
  EXPECT_GT(seen[1] + seen[2] + seen[3], 0);  // the pool's own threads ran some
}

// wake_all() queues one no-op per own thread and nothing for a pool without
// threads; the pool works on as before.
TEST(WorkerPool, WakeAllQueuesANoOpPerOwnThread) {
  WorkerPool idle(0);
  idle.wake_all();
  EXPECT_FALSE(idle.run_one());
  WorkerPool pool(2);
  pool.wake_all();
  std::atomic<int> ran{0};
  std::vector<std::shared_ptr<const TaskDone>> done;
  for (int i = 0; i < 8; ++i) done.push_back(pool.run([&] { ++ran; }));
  for (auto& d : done) d->get();
  EXPECT_EQ(ran.load(), 8);
}

TEST(WorkerPool, DestroyedWithTasksQueuedRunsThemAll) {
  std::atomic<int> count{0};
  std::vector<std::shared_ptr<const TaskDone>> done;
  {
    WorkerPool pool(1);
    for (int i = 0; i < 50; ++i) done.push_back(pool.run([&] { count.fetch_add(1); }));
  }
  EXPECT_EQ(count.load(), 50);
  for (const auto& d : done) EXPECT_TRUE(d->ready());
}

}  // namespace
}  // namespace pinhole::processing::runtime
