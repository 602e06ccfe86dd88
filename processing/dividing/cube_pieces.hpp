#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "dividing/line_run.hpp"

namespace pinhole::processing::dividing {

// What one connected piece of a divided voxel cube holds, in cell units (n
// cells per voxel edge).
struct PieceStats {
  std::int64_t cells = 0;
  // Sums over its cells of 2u + 1, 2v + 1, 2w + 1 (twice the centres, in cells).
  std::array<std::int64_t, 3> twice_centre{};
  // Faces between its cells and outside cells of the same voxel cube, per axis.
  std::array<std::int64_t, 3> faces{};
  std::array<int, 3> lo{}, hi{};  // its cells span [lo, hi) per axis
};

// The pieces of one voxel cube: its inside cells joined through shared faces.
// Cells of one x-line are one run; runs of lines next to each other in y or z
// join when they overlap. Pieces are numbered by their first line (v + n w).
struct CubePieces {
  std::vector<std::uint16_t> line_piece;  // per line; unused for an empty line
  std::vector<PieceStats> pieces;
  std::vector<std::int32_t> parent;  // scratch

  // runs: n * n lines as divide_cube() gives them.
  void find(std::span<const LineRun> runs, int n);
};

}  // namespace pinhole::processing::dividing
