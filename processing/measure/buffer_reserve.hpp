#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace pinhole::processing::mc {

// Work buffers one measurer leaves for the next, shared by a process's
// measurers (any thread): the parallel mode keeps a few dozen slices' masks
// and labels in flight, and allocating and first touching them again for
// every measurer cost two threads 2-3 % of their speed (docs/performance.md,
// "22 Dec 2026, session 11"). Bounded: it never keeps more than max_bytes,
// as each buffer's owner counts them.
template <class T>
class BufferReserve {
 public:
  explicit BufferReserve(std::size_t max_bytes) : max_bytes_(max_bytes) {}

  // A kept buffer, or null when none is.
  std::unique_ptr<T> take() {
    std::lock_guard lock(mutex_);
    if (kept_.empty()) return nullptr;
    auto [buffer, bytes] = std::move(kept_.back());
    kept_.pop_back();
    bytes_ -= bytes;
    return std::move(buffer);
  }

  // Keeps as many of buffers as fit (bytes_of(buffer) each), frees the rest;
  // buffers is left empty.
  template <class BytesOf>
  void keep(std::vector<std::unique_ptr<T>>& buffers, BytesOf bytes_of) {
    {
      std::lock_guard lock(mutex_);
      for (std::unique_ptr<T>& b : buffers) {
        if (!b) continue;
        const std::size_t bytes = bytes_of(*b);
        if (bytes_ + bytes > max_bytes_) continue;
        bytes_ += bytes;
        kept_.emplace_back(std::move(b), bytes);
      }
    }
    buffers.clear();  // frees what did not fit, outside the lock
  }

  std::size_t bytes() const {
    std::lock_guard lock(mutex_);
    return bytes_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::unique_ptr<T>, std::size_t>> kept_;
  std::size_t bytes_ = 0;
  const std::size_t max_bytes_;
};

}  // namespace pinhole::processing::mc
