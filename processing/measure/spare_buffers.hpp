#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace pinhole::processing::mc {

// A few released buffers kept for the next slices, so that steady-state
// streaming reuses memory instead of allocating a slice's worth per push.
// Bounded: it never holds more than kKept buffers.
template <class T>
class SpareBuffers {
 public:
  static constexpr std::size_t kKept = 4;

  std::vector<T> take() {
    if (spare_.empty()) return {};
    std::vector<T> v = std::move(spare_.back());
    spare_.pop_back();
    return v;
  }
  // Takes v's storage (v is left empty and without capacity either way).
  void give(std::vector<T>& v) {
    if (v.capacity() > 0 && spare_.size() < kKept) {
      v.clear();
      spare_.push_back(std::move(v));
    }
    std::vector<T>().swap(v);
  }

 private:
  std::vector<std::vector<T>> spare_;
};

}  // namespace pinhole::processing::mc
