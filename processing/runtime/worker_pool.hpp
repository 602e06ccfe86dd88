#pragma once

// Threads that run tasks first in, first out: the measurer's parallel mode
// (MeasureSettings::threads). A thread that queues tasks takes part: rather
// than wait for a result it runs the oldest queued task itself (run_one()),
// so N threads of work need N - 1 of the pool's own.
// The measurer queues only tasks whose inputs are ready: no task waits for
// another, so tasks of several measurers can share one pool.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace pinhole::processing::runtime {

// A queued task's completion, for whoever queued it. Not a std::future: a
// packaged task's result is set through std::call_once, whose glibc
// implementation makes a futex syscall every time, and syscalls are
// expensive on a VM; this one makes one only when someone is waiting.
class TaskDone {
 public:
  bool ready() const { return done_.load(std::memory_order_acquire); }
  // Until the task has run.
  void wait() const {
    while (!ready()) done_.wait(false, std::memory_order_acquire);
  }
  // wait(), then the task's exception, if it threw, rethrown.
  void get() const {
    wait();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  friend class WorkerPool;
  void finish(std::exception_ptr error) {
    error_ = std::move(error);
    done_.store(true, std::memory_order_release);
    done_.notify_all();
  }

  std::atomic<bool> done_{false};
  std::exception_ptr error_;
};

class WorkerPool {
 public:
  explicit WorkerPool(int own_threads = 0);
  // Runs every task already queued, then joins the threads.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Starts threads until the pool has at least own_threads; never stops any.
  void grow_to(int own_threads);
  // Queues a task; its exception, if any, is kept for TaskDone::get().
  std::shared_ptr<const TaskDone> run(std::function<void()> task);
  // Runs the oldest queued task on the calling thread; false if none is queued.
  bool run_one();
  // Wakes every own thread (a task that does nothing, each), so that they
  // are awake and spinning for the tasks about to come: waking a sleeping
  // thread takes tens of microseconds on a VM.
  void wake_all();

  // Which thread this is: i + 1 for a pool's own thread i, 0 for any other
  // (a thread that queues tasks). What a task writes can be kept for the next
  // task on the same thread, whose cache still holds it (BufferReserve).
  static int thread_slot();

 private:
  struct Queued {
    std::function<void()> task;
    std::shared_ptr<TaskDone> done;  // the pool's reference outlives finish()
  };
  static void run_task(Queued& q);
  void work(int slot);

  static constexpr std::chrono::microseconds kSpinBeforeSleep{200};

  std::mutex mutex_;
  std::atomic<int> queued_{0};  // queue_.size(), readable without the lock
  std::condition_variable wake_;
  std::deque<Queued> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace pinhole::processing::runtime
