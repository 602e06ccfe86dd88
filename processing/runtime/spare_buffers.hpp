#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace pinhole::processing::runtime {

// An allocator whose resize() leaves new elements uninitialised: a slice
// buffer is overwritten by its copy at once, and zero-filling it first was a
// tenth of the measurer's time.
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

template <class T>
using SliceBuffer = std::vector<T, UninitialisedAllocator<T>>;

// A few released buffers kept for the next slices, so that steady-state
// streaming reuses memory instead of allocating a slice's worth per push.
// Bounded: it never holds more than kKept buffers.
template <class T>
class SpareBuffers {
 public:
  static constexpr std::size_t kKept = 4;  // by default: what one thread keeps in use
  // More for the measurer's parallel mode, which has more slices in flight.
  void keep(std::size_t count) { kept_ = count; }

  SliceBuffer<T> take() {
    if (spare_.empty()) return {};
    SliceBuffer<T> v = std::move(spare_.back());
    spare_.pop_back();
    return v;
  }
  // Takes v's storage (v is left empty and without capacity either way).
  void give(SliceBuffer<T>& v) {
    if (v.capacity() > 0 && spare_.size() < kept_) {
      v.clear();
      spare_.push_back(std::move(v));
    }
    SliceBuffer<T>().swap(v);
  }

 private:
  std::vector<SliceBuffer<T>> spare_;
  std::size_t kept_ = kKept;
};

}  // namespace pinhole::processing::runtime
