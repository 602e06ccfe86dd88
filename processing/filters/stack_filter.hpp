#pragma once

// A 3-D prefilter over a z-stack whose slices arrive in any order: slice k is
// finished once every slice its window needs is present, so the output never
// depends on the arrival order, and input slices are dropped once no
// unfinished slice needs them (memory is the window, not the stack).

#include <cstddef>
#include <vector>

namespace pinhole::processing::filters {

class StackFilter {
 public:
  virtual ~StackFilter() = default;
  // Adds slice k (values row-major, width x height) at z_um. Returns the
  // slices this completed, in increasing order; take() hands each over once.
  // Throws std::logic_error on an index out of range or added twice.
  virtual std::vector<int> add(int k, double z_um, std::vector<float> values) = 0;
  virtual std::vector<float> take(int k) = 0;
  // Blur the filter adds, as variances in um^2 (x, y, and z at slice k once
  // finished), for the blur-bias correction; 0 for a rank filter, which
  // keeps edges where they are.
  virtual double variance_x_um2() const = 0;
  virtual double variance_y_um2() const = 0;
  virtual double variance_z_um2(int k) const = 0;
  virtual std::size_t slices_held() const = 0;  // input slices in memory (for tests)

  // Slice-sized buffers, recycled: callers take their input buffers here and
  // give back what take() returned once done with it, and the filters do the
  // same inside, so steady-state streaming allocates (and page-faults in) no
  // slice-sized memory. buffer() has size n and unspecified contents.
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

 private:
  static constexpr std::size_t kSpareBuffers = 2;
  std::vector<std::vector<float>> spare_;
};

}  // namespace pinhole::processing::filters
