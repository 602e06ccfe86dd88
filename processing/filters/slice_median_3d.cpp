#include "filters/slice_median_3d.hpp"

#include <algorithm>
#include <stdexcept>

namespace pinhole::processing::filters {

SliceMedian3D::SliceMedian3D(int width, int height, int depth)
    : width_(width), height_(height), depth_(depth), slices_(std::size_t(depth)) {}

bool SliceMedian3D::ready(int k) const {
  for (int j = std::max(0, k - 1); j <= std::min(depth_ - 1, k + 1); ++j) {
    if (!slices_[j].present) return false;
  }
  return true;
}

void SliceMedian3D::finish(int k) {
  const int z0 = std::max(0, k - 1), z1 = std::min(depth_ - 1, k + 1);
  Slice& s = slices_[k];
  s.done = buffer(std::size_t(width_) * height_);
  float window[27];
  for (int y = 0; y < height_; ++y) {
    const int y0 = std::max(0, y - 1), y1 = std::min(height_ - 1, y + 1);
    for (int x = 0; x < width_; ++x) {
      const int x0 = std::max(0, x - 1), x1 = std::min(width_ - 1, x + 1);
      int n = 0;
      for (int z = z0; z <= z1; ++z) {
        const float* plane = slices_[z].input.data();
        for (int yy = y0; yy <= y1; ++yy) {
          for (int xx = x0; xx <= x1; ++xx) window[n++] = plane[std::size_t(yy) * width_ + xx];
        }
      }
      std::nth_element(window, window + n / 2, window + n);
      s.done[std::size_t(y) * width_ + x] = window[n / 2];
    }
  }
  s.finished = true;
}

void SliceMedian3D::drop_unneeded(int k) {
  if (k < 0 || k >= depth_ || slices_[k].input.empty()) return;
  for (int j = std::max(0, k - 1); j <= std::min(depth_ - 1, k + 1); ++j) {
    if (!slices_[j].finished) return;
  }
  recycle(slices_[k].input);
}

std::vector<int> SliceMedian3D::add(int k, double /*z_um*/, SliceInput input) {
  if (k < 0 || k >= depth_ || slices_[k].present) {
    throw std::logic_error("SliceMedian3D: slice index out of range or added twice");
  }
  slices_[k].present = true;
  slices_[k].input = buffer(std::size_t(width_) * height_);
  input.to_floats(slices_[k].input.data(), slices_[k].input.size());
  released(k);
  std::vector<int> finished;
  for (int j = std::max(0, k - 1); j <= std::min(depth_ - 1, k + 1); ++j) {
    if (!slices_[j].finished && ready(j)) {
      finish(j);
      finished.push_back(j);
    }
  }
  for (int j = k - 2; j <= k + 2; ++j) drop_unneeded(j);
  return finished;
}

std::vector<float> SliceMedian3D::take(int k) {
  Slice& s = slices_[k];
  if (!s.finished || s.taken) throw std::logic_error("SliceMedian3D: slice not ready or taken");
  s.taken = true;
  return std::move(s.done);
}

std::size_t SliceMedian3D::slices_held() const {
  std::size_t n = 0;
  for (const Slice& s : slices_) n += !s.input.empty();
  return n;
}

}  // namespace pinhole::processing::filters
