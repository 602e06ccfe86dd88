#pragma once

// Threads that run tasks first in, first out: the measurer's parallel mode
// (MeasureSettings::threads). The thread that queues the tasks takes part:
// rather than wait for a result it runs the oldest queued task itself
// (run_one()), so a pool for N threads has N - 1 of its own.
// The measurer queues only tasks whose inputs are ready: no task waits for
// another.

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

namespace pinhole::processing::mc {

class WorkerPool {
 public:
  explicit WorkerPool(int own_threads);
  // Runs every task already queued, then joins the threads.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues a task. The future carries its exception, if any.
  std::shared_future<void> run(std::function<void()> task);
  // Runs the oldest queued task on the calling thread; false if none is queued.
  bool run_one();

 private:
  void work();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::packaged_task<void()>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace pinhole::processing::mc
