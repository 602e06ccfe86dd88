#pragma once
// Which acquired planes form the main OME image of a possibly incomplete stack.
//
// Rule: the longest run of adjacent grid positions at which every channel was
// acquired (the lowest such run on a tie). If no grid position has every
// channel, the longest run of a single channel (the lowest channel index on a
// tie). Everything else acquired is set aside, by channel, in z order. This
// keeps the main image on a uniform z grid and never invents pixels.

#include <vector>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"

namespace pinhole::acquisition::detail {

struct StackPartition {
  int first_z = 0;
  int size_z = 0;                  // 0 only when nothing was acquired
  std::vector<int> channels;       // layout channel indices of the main image
  std::vector<PlaneIndex> in_stack;  // z outer, channel inner (DimensionOrder XYCZT)
  std::vector<std::vector<PlaneIndex>> set_aside;  // [layout channel] -> planes in z order
  std::vector<PlaneIndex> missing;
  bool complete = false;
};

// present[z * size_c + c] says whether plane (z, c) was written.
StackPartition partition_planes(int size_z, int size_c, const std::vector<bool>& present);

}  // namespace pinhole::acquisition::detail
