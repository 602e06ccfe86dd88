#pragma once

// Binary phantoms for the binary measurer's tests: an ellipsoid voxelised
// exactly, a voxel in when its centre is inside (no blur, no partial volume),
// as 0 / 255 slices; and the cases of the binary accuracy sweep.

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "pinhole/processing/binary_area.hpp"
#include "support/phantom.hpp"

namespace pinhole::processing::testing {

struct BinaryPhantom {
  Grid grid;
  double step_z_um = 0;
  std::vector<std::vector<std::uint8_t>> slices;  // 0 / 255, x fastest
};

// Voxel (i, j, k) is centred at (i dx, j dy, k dz); in when normalized_radius < 1.
inline BinaryPhantom voxelise(const std::vector<Ellipsoid>& objects, int width, int height,
                              int depth, const VoxelSize& voxel_um) {
  BinaryPhantom p;
  p.grid = Grid{width, height, depth, voxel_um[0], voxel_um[1]};
  p.step_z_um = voxel_um[2];
  p.slices.assign(depth, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height, 0));
  for (int k = 0; k < depth; ++k) {
    for (int j = 0; j < height; ++j) {
      for (int i = 0; i < width; ++i) {
        for (const Ellipsoid& e : objects) {
          if (e.normalized_radius({i * voxel_um[0], j * voxel_um[1], k * voxel_um[2]}) < 1) {
            p.slices[k][static_cast<std::size_t>(j) * width + i] = 255;
          }
        }
      }
    }
  }
  return p;
}

// One ellipsoid in a stack with two empty voxels around its box, centred at
// a random sub-voxel position.
inline BinaryPhantom voxelise_alone(Ellipsoid& e, const VoxelSize& voxel_um, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  int size[3];
  for (int a = 0; a < 3; ++a) {
    double s2 = 0;
    for (int b = 0; b < 3; ++b) s2 += std::pow(e.rotation[a][b] * e.semi_axes_um[b], 2);
    const double extent = std::sqrt(s2);
    size[a] = static_cast<int>(std::ceil(2 * extent / voxel_um[a])) + 6;
    e.center_um[a] = (2.5 + u(rng)) * voxel_um[a] + extent;
  }
  return voxelise({e}, size[0], size[1], size[2], voxel_um);
}

inline SliceView slice_view(const BinaryPhantom& p, int k) {
  return SliceView{p.grid.width, p.grid.height, 8, p.slices[k].data(), 0};
}

}  // namespace pinhole::processing::testing
