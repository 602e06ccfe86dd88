#pragma once

#include <ostream>

namespace pinhole::processing {

// The sampling grid of the final stack. z positions are not part of it: each
// slice brings its own (the stage read-back), so the z spacing may vary.
struct Grid {
  int width = 0, height = 0;
  int depth = 0;  // number of slices of the final grid
  double pixel_x_um = 0, pixel_y_um = 0;
};

inline std::ostream& operator<<(std::ostream& os, const Grid& g) {
  return os << "Grid{" << g.width << "x" << g.height << "x" << g.depth << ", pixel "
            << g.pixel_x_um << "x" << g.pixel_y_um << " um}";
}

}  // namespace pinhole::processing
