#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "dividing/line_run.hpp"

namespace pinhole::processing::dividing {

// The 8 samples of a voxel cube, corner b = x + 2 y + 4 z (x, y, z in {0, 1}).
using CubeCorners = std::array<std::int32_t, 8>;

// The report's recursion on one voxel cube whose corners straddle iso: a cube
// whose corners are all >= iso is inside, all < iso outside (the trilinear
// interpolant lies between its corners' values); any other is divided into 8
// down to an edge of 1 / 2^levels, where a cube that still straddles is inside
// when the interpolant at its centre is >= iso. Values are exact integers
// (samples times n^3 at the corners of the n = 2^levels cells), so the result
// is the same as testing every cell's centre, bit for bit.
//
// runs: n * n entries, line (v, w) (y and z cell index) at v + n w; receives
// that line's inside cells along x.
void divide_cube(const CubeCorners& corners, double iso, int levels, std::span<LineRun> runs);

// The trilinear interpolant at a cell centre, times (2n)^3: what divide_cube()
// decides each smallest cube by, for tests that check it cell by cell.
std::int64_t centre_value_scaled(const CubeCorners& corners, int n, int u, int v, int w);

}  // namespace pinhole::processing::dividing
