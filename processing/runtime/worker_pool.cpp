#include "runtime/worker_pool.hpp"

#include <chrono>
#include <utility>

namespace pinhole::processing::runtime {

WorkerPool::WorkerPool(int own_threads) { grow_to(own_threads); }

void WorkerPool::grow_to(int own_threads) {
  std::lock_guard lock(mutex_);
  while (int(threads_.size()) < own_threads) {
    threads_.emplace_back([this, slot = int(threads_.size()) + 1] { work(slot); });
  }
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
  while (run_one()) {
  }
}

std::shared_ptr<const TaskDone> WorkerPool::run(std::function<void()> task) {
  auto done = std::make_shared<TaskDone>();
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(Queued{std::move(task), done});
    queued_.store(int(queue_.size()), std::memory_order_relaxed);
  }
  wake_.notify_one();
  return done;
}

void WorkerPool::run_task(Queued& q) {
  std::exception_ptr error;
  try {
    q.task();
  } catch (...) {
    error = std::current_exception();
  }
  q.done->finish(std::move(error));
}

void WorkerPool::wake_all() {
  int threads = 0;
  {
    std::lock_guard lock(mutex_);
    threads = int(threads_.size());
  }
  for (int i = 0; i < threads; ++i) run([] {});
}

bool WorkerPool::run_one() {
  Queued q;
  {
    std::lock_guard lock(mutex_);
    if (queue_.empty()) return false;
    q = std::move(queue_.front());
    queue_.pop_front();
    queued_.store(int(queue_.size()), std::memory_order_relaxed);
  }
  run_task(q);
  return true;
}

namespace {
thread_local int this_thread_slot = 0;
}  // namespace

int WorkerPool::thread_slot() { return this_thread_slot; }

void WorkerPool::work(int slot) {
  this_thread_slot = slot;
  for (;;) {
    Queued q;
    // A measurer queues its next task within microseconds of the last one
    // finishing; waking a sleeping thread costs more than that on a VM.
    const auto spin_until = std::chrono::steady_clock::now() + kSpinBeforeSleep;
    while (queued_.load(std::memory_order_relaxed) == 0 && std::chrono::steady_clock::now() < spin_until) {
      std::this_thread::yield();
    }
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left
      q = std::move(queue_.front());
      queue_.pop_front();
      queued_.store(int(queue_.size()), std::memory_order_relaxed);
    }
    run_task(q);
  }
}

}  // namespace pinhole::processing::runtime
