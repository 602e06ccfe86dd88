#include "segmentation/thresholded_objects.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace pinhole::processing::segmentation {

namespace {

template <class T>
void add_runs(const T* row, int width, int y, int z, long threshold, std::vector<VoxelRun>& out) {
  int x = 0;
  while (x < width) {
    while (x < width && long(row[x]) < threshold) ++x;
    if (x == width) break;
    const int x0 = x;
    while (x < width && long(row[x]) >= threshold) ++x;
    out.push_back({z, y, x0, x});
  }
}

// Union-find over run indices; the root is the smallest index, so the
// components come out numbered by their first run.
struct RunForest {
  std::vector<std::uint32_t> parent;
  explicit RunForest(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

ThresholdedStack::ThresholdedStack(int width, int height, int depth, double iso)
    : width_(width),
      height_(height),
      depth_(depth),
      iso_(iso),
      runs_(depth),
      row_begin_(depth),
      present_(depth, false) {
  if (width < 1 || height < 1 || depth < 1) throw std::invalid_argument("ellipse fit: empty stack");
  if (!std::isfinite(iso))
    throw std::invalid_argument("ellipse fit: the iso must be a finite number");
}

void ThresholdedStack::add(int z, const SliceView& slice) {
  if (z < 0 || z >= depth_) {
    throw std::invalid_argument("slice " + std::to_string(z) + " is outside the stack (0.." +
                                std::to_string(depth_ - 1) + ")");
  }
  if (present_[z]) throw std::invalid_argument("slice " + std::to_string(z) + " given twice");
  if (slice.width != width_ || slice.height != height_) {
    throw std::invalid_argument("slice " + std::to_string(z) + " is " +
                                std::to_string(slice.width) + "x" + std::to_string(slice.height) +
                                ", the stack " + std::to_string(width_) + "x" +
                                std::to_string(height_));
  }
  if ((slice.bits != 8 && slice.bits != 16) || (bits_ != 0 && slice.bits != bits_)) {
    throw std::invalid_argument("slice " + std::to_string(z) + ": " + std::to_string(slice.bits) +
                                " bits (8 or 16, the same for every slice)");
  }
  bits_ = slice.bits;
  // v >= iso for integer v is v >= ceil(iso); clamped so it fits a long.
  const long threshold = long(std::clamp(std::ceil(iso_), -1.0, 65536.0));
  const std::size_t stride =
      slice.row_stride_bytes ? slice.row_stride_bytes : std::size_t(width_) * (bits_ / 8);
  std::vector<VoxelRun>& runs = runs_[z];
  std::vector<std::uint32_t>& begin = row_begin_[z];
  begin.assign(std::size_t(height_) + 1, 0);
  for (int y = 0; y < height_; ++y) {
    begin[y] = std::uint32_t(runs.size());
    const void* row = static_cast<const unsigned char*>(slice.data) + std::size_t(y) * stride;
    if (bits_ == 8) {
      add_runs(static_cast<const std::uint8_t*>(row), width_, y, z, threshold, runs);
    } else {
      add_runs(static_cast<const std::uint16_t*>(row), width_, y, z, threshold, runs);
    }
  }
  begin[height_] = std::uint32_t(runs.size());
  present_[z] = true;
  ++received_;
}

std::vector<ThresholdedObject> ThresholdedStack::objects() const {
  if (!complete()) throw std::logic_error("ellipse fit: not every slice has arrived");
  std::vector<std::uint32_t> base(std::size_t(depth_) + 1, 0);
  for (int z = 0; z < depth_; ++z) base[z + 1] = base[z] + std::uint32_t(runs_[z].size());
  RunForest forest(base[depth_]);
  // Joins the runs of two rows whose x ranges overlap (face neighbours).
  auto join_rows = [&](int za, int ya, int zb, int yb) {
    std::uint32_t a = row_begin_[za][ya], a_end = row_begin_[za][ya + 1];
    std::uint32_t b = row_begin_[zb][yb], b_end = row_begin_[zb][yb + 1];
    while (a < a_end && b < b_end) {
      const VoxelRun& ra = runs_[za][a];
      const VoxelRun& rb = runs_[zb][b];
      if (ra.x0 < rb.x1 && rb.x0 < ra.x1) forest.join(base[za] + a, base[zb] + b);
      if (ra.x1 < rb.x1)
        ++a;
      else
        ++b;
    }
  };
  for (int z = 0; z < depth_; ++z) {
    for (int y = 0; y < height_; ++y) {
      if (y > 0) join_rows(z, y, z, y - 1);
      if (z > 0) join_rows(z, y, z - 1, y);
    }
  }
  std::vector<ThresholdedObject> objects;
  std::vector<std::int32_t> object_of(base[depth_], -1);
  for (int z = 0; z < depth_; ++z) {
    for (std::uint32_t i = 0; i < runs_[z].size(); ++i) {
      const std::uint32_t root = forest.find(base[z] + i);
      if (object_of[root] < 0) {
        object_of[root] = std::int32_t(objects.size());
        ThresholdedObject fresh;
        fresh.lo = {width_, height_, depth_};
        fresh.hi = {-1, -1, -1};
        objects.push_back(fresh);
      }
      ThresholdedObject& o = objects[std::size_t(object_of[root])];
      const VoxelRun& r = runs_[z][i];
      o.runs.push_back(r);
      o.voxels += std::uint64_t(r.x1 - r.x0);
      o.lo = {std::min(o.lo[0], r.x0), std::min(o.lo[1], r.y), std::min(o.lo[2], r.z)};
      o.hi = {std::max(o.hi[0], r.x1 - 1), std::max(o.hi[1], r.y), std::max(o.hi[2], r.z)};
    }
  }
  return objects;
}

ObjectBox object_box(const ThresholdedObject& object, int margin) {
  ObjectBox box;
  for (int a = 0; a < 3; ++a) {
    box.origin[a] = object.lo[a] - margin;
    box.size[a] = object.hi[a] - object.lo[a] + 1 + 2 * margin;
  }
  box.in.assign(std::size_t(box.size[0]) * box.size[1] * box.size[2], 0);
  for (const VoxelRun& r : object.runs) {
    const std::size_t row =
        (std::size_t(r.z - box.origin[2]) * box.size[1] + (r.y - box.origin[1])) * box.size[0];
    std::fill(box.in.begin() + std::ptrdiff_t(row + (r.x0 - box.origin[0])),
              box.in.begin() + std::ptrdiff_t(row + (r.x1 - box.origin[0])), std::uint8_t(255));
  }
  return box;
}

}  // namespace pinhole::processing::segmentation
