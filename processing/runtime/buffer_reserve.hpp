#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace pinhole::processing::runtime {

// Work buffers kept for reuse, within a measurer and from one measurer to
// the next, each for the thread that last wrote it (its slot: 0 for any
// thread not a pool's own, WorkerPool::thread_slot()). The parallel mode has
// a few dozen slices' masks, labels and slab results in flight; buffers
// allocated anew for every measurer, or handed to the other core, cost two
// threads 2-3 % of their speed (docs/performance.md, "22 Dec 2026, session
// 11"). Bounded: a slot never keeps more than max_bytes, as the giver counts
// each buffer.
template <class T>
class BufferReserve {
 public:
  static constexpr int kSlots = 64;

  explicit BufferReserve(std::size_t max_bytes_per_slot) : max_bytes_(max_bytes_per_slot) {}

  // A buffer kept for this slot, or null when none is.
  std::unique_ptr<T> take(int slot) {
    Slot& s = slots_[index(slot)];
    std::lock_guard lock(s.mutex);
    if (s.kept.empty()) return nullptr;
    auto [buffer, bytes] = std::move(s.kept.back());
    s.kept.pop_back();
    s.bytes -= bytes;
    return std::move(buffer);
  }

  // Keeps buffer (of `bytes`) for the slot, or frees it when the slot is
  // full (a parameter: freed after the lock is let go).
  void keep(int slot, std::unique_ptr<T> buffer, std::size_t bytes) {
    if (!buffer) return;
    Slot& s = slots_[index(slot)];
    std::lock_guard lock(s.mutex);
    if (s.bytes + bytes > max_bytes_) return;
    s.bytes += bytes;
    s.kept.emplace_back(std::move(buffer), bytes);
  }

  std::size_t bytes(int slot) const {
    const Slot& s = slots_[index(slot)];
    std::lock_guard lock(s.mutex);
    return s.bytes;
  }

 private:
  struct Slot {
    mutable std::mutex mutex;
    std::vector<std::pair<std::unique_ptr<T>, std::size_t>> kept;
    std::size_t bytes = 0;
  };
  static std::size_t index(int slot) { return std::size_t(slot) % kSlots; }

  std::array<Slot, kSlots> slots_;
  const std::size_t max_bytes_;
};

}  // namespace pinhole::processing::runtime
