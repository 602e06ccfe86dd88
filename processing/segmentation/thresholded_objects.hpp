#pragma once

// The objects of a thresholded stack, for the ellipse fit: each slice is
// thresholded as it arrives (a voxel is in when its value is >= iso) and kept
// only as runs of in-voxels along x; the objects are the face-connected (6-
// neighbour) components of those runs, each cut out into a box of its own.

#include <array>
#include <cstdint>
#include <vector>

#include "pinhole/processing/slice.hpp"

namespace pinhole::processing::segmentation {

// In-voxels x0 <= x < x1 of row y of slice z.
struct VoxelRun {
  int z = 0, y = 0, x0 = 0, x1 = 0;
};

struct ThresholdedObject {
  std::vector<VoxelRun> runs;     // in (z, y, x) order
  std::array<int, 3> lo{}, hi{};  // voxel bounding box, x y z, inclusive
  std::uint64_t voxels = 0;
};

// An object's in-voxels in its bounding box grown by `margin` voxels on every
// side (so every plane through it has background all round): value 255 in,
// 0 out, x fastest. origin = the stack index of the box's voxel (0, 0, 0).
struct ObjectBox {
  std::array<int, 3> origin{};
  std::array<int, 3> size{};
  std::vector<std::uint8_t> in;
  std::uint8_t at(int x, int y, int z) const {
    return in[(std::size_t(z) * size[1] + y) * size[0] + x];
  }
};
ObjectBox object_box(const ThresholdedObject& object, int margin);

class ThresholdedStack {
 public:
  ThresholdedStack(int width, int height, int depth, double iso);

  // Throws std::invalid_argument on a wrong size, bit depth, index or a
  // slice given twice.
  void add(int z, const SliceView& slice);
  bool complete() const { return received_ == depth_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int depth() const { return depth_; }

  // The face-connected components, ordered by their first voxel in (z, y, x).
  std::vector<ThresholdedObject> objects() const;

 private:
  int width_, height_, depth_;
  double iso_;
  int bits_ = 0;
  int received_ = 0;
  // Per slice: its runs in (y, x) order, and where each row's begin.
  std::vector<std::vector<VoxelRun>> runs_;
  std::vector<std::vector<std::uint32_t>> row_begin_;
  std::vector<bool> present_;
};

}  // namespace pinhole::processing::segmentation
