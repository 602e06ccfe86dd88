#pragma once

// A 3-D prefilter over a z-stack whose slices arrive in any order: slice k is
// finished once every slice its window needs is present, so the output never
// depends on the arrival order, and input slices are released once no
// unfinished slice needs them (memory is the window, not the stack).

#include <cstddef>
#include <utility>
#include <vector>

#include "filters/slice_input.hpp"

namespace pinhole::processing::filters {

class StackFilter {
 public:
  virtual ~StackFilter() = default;
  // Adds slice k at z_um. Returns the slices this completed, in increasing
  // order; take() hands each over once. The input's samples must stay where
  // they are until take_released() names k.
  // Throws std::logic_error on an index out of range or added twice.
  virtual std::vector<int> add(int k, double z_um, SliceInput input) = 0;
  // Float samples (row-major, width x height), kept by the filter.
  std::vector<int> add(int k, double z_um, std::vector<float> values) {
    return add(k, z_um, SliceInput::owning(std::move(values)));
  }
  virtual std::vector<float> take(int k) = 0;
  // Blur the filter adds, as variances in um^2 (x, y, and z at slice k once
  // finished), for the blur-bias correction; 0 for a rank filter, which
  // keeps edges where they are.
  virtual double variance_x_um2() const = 0;
  virtual double variance_y_um2() const = 0;
  virtual double variance_z_um2(int k) const = 0;
  virtual std::size_t slices_held() const = 0;  // input slices held, borrowed or copied (for tests)

  // The input slices released since the last call: the filter no longer
  // reads their samples, and the caller may free them.
  std::vector<int> take_released() { return std::exchange(released_, {}); }

  // Slice-sized buffers, recycled: callers give back what take() returned
  // once done with it, and the filters take their buffers here, so
  // steady-state streaming allocates (and page-faults in) no slice-sized
  // memory. buffer() has size n and unspecified contents.
  std::vector<float> buffer(std::size_t n) {
    if (spare_.empty() || spare_.back().size() != n) return std::vector<float>(n);
    std::vector<float> v = std::move(spare_.back());
    spare_.pop_back();
    return v;
  }
  void recycle(std::vector<float>& v) {
    if (!v.empty() && spare_.size() < kSpareBuffers) spare_.push_back(std::move(v));
    std::vector<float>().swap(v);
  }

 protected:
  void released(int k) { released_.push_back(k); }

 private:
  static constexpr std::size_t kSpareBuffers = 2;
  std::vector<std::vector<float>> spare_;
  std::vector<int> released_;
};

}  // namespace pinhole::processing::filters
