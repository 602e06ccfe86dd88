// One voxel cube divided: the octree's runs against every smallest cube's
// own centre, and the pieces' cells, faces and bounds against a count.

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <vector>

#include "dividing/cube_octree.hpp"
#include "dividing/cube_pieces.hpp"

namespace pinhole::processing::dividing {
namespace {

CubeCorners random_corners(std::mt19937_64& rng, int top) {
  std::uniform_int_distribution<int> value(0, top);
  CubeCorners c;
  for (auto& x : c) x = value(rng);
  return c;
}

bool centre_in(const CubeCorners& c, int n, int u, int v, int w, double iso) {
  return double(centre_value_scaled(c, n, u, v, w)) >= iso * 8.0 * n * n * n;
}

TEST(DividingCubesOctree, RunsEqualEveryCellsCentre) {
  std::mt19937_64 rng(7);
  int straddling = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const CubeCorners c = random_corners(rng, trial % 2 ? 255 : 65535);
    const double iso = trial % 2 ? 127.5 + trial % 7 : 30000.0 + 31 * trial;
    for (int levels = 0; levels <= 5; ++levels) {
      const int n = 1 << levels;
      std::vector<LineRun> runs(std::size_t(n) * n);
      divide_cube(c, iso, levels, runs);
      for (int w = 0; w < n; ++w) {
        for (int v = 0; v < n; ++v) {
          const LineRun r = runs[std::size_t(v) + std::size_t(n) * w];
          for (int u = 0; u < n; ++u) {
            ASSERT_EQ(r.holds(u), centre_in(c, n, u, v, w, iso))
                << "trial " << trial << " levels " << levels << " cell " << u << "," << v << ","
                << w;
          }
        }
      }
      if (levels == 5) {
        bool any = false, all = true;
        for (const LineRun& r : runs) any |= !r.empty(), all &= r.length() == n;
        straddling += any && !all;
      }
    }
  }
  EXPECT_GT(straddling, 200);  // the trials really straddle, they are not all one side
}

TEST(DividingCubesOctree, ExactLevelsAtTheCornersValue) {
  // A corner exactly at the level is in; the interpolant between two corners
  // at the level is the level, in too.
  const CubeCorners c{130, 130, 0, 0, 0, 0, 0, 0};
  std::vector<LineRun> runs(16);
  divide_cube(c, 130, 2, runs);
  for (int u = 0; u < 4; ++u) EXPECT_EQ(runs[0].holds(u), centre_in(c, 4, u, 0, 0, 130));
  EXPECT_TRUE(runs[15].empty());
}

TEST(DividingCubesPieces, CellsFacesAndBoundsMatchACount) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const int levels = 1 + trial % 4, n = 1 << levels;
    const CubeCorners c = random_corners(rng, 255);
    std::vector<LineRun> runs(std::size_t(n) * n);
    divide_cube(c, 128, levels, runs);
    CubePieces pieces;
    pieces.find(runs, n);
    auto in = [&](int u, int v, int w) {
      return u >= 0 && v >= 0 && w >= 0 && u < n && v < n && w < n &&
             runs[std::size_t(v) + std::size_t(n) * w].holds(u);
    };
    auto piece = [&](int, int v, int w) {
      return pieces.line_piece[std::size_t(v) + std::size_t(n) * w];
    };
    std::vector<PieceStats> want(pieces.pieces.size());
    for (auto& p : want) p.lo = {n, n, n};
    for (int w = 0; w < n; ++w) {
      for (int v = 0; v < n; ++v) {
        for (int u = 0; u < n; ++u) {
          if (!in(u, v, w)) continue;
          PieceStats& p = want[piece(u, v, w)];
          ++p.cells;
          p.twice_centre[0] += 2 * u + 1;
          p.twice_centre[1] += 2 * v + 1;
          p.twice_centre[2] += 2 * w + 1;
          p.lo = {std::min(p.lo[0], u), std::min(p.lo[1], v), std::min(p.lo[2], w)};
          p.hi = {std::max(p.hi[0], u + 1), std::max(p.hi[1], v + 1), std::max(p.hi[2], w + 1)};
          const int d[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
          for (int a = 0; a < 3; ++a) {
            for (int s = -1; s <= 1; s += 2) {
              const int x = u + s * d[a][0], y = v + s * d[a][1], z = w + s * d[a][2];
              const bool inside_cube = x >= 0 && y >= 0 && z >= 0 && x < n && y < n && z < n;
              if (inside_cube && !in(x, y, z)) ++p.faces[a];
              // Face neighbours inside are one piece.
              if (inside_cube && in(x, y, z)) {
                ASSERT_EQ(piece(x, y, z), piece(u, v, w)) << trial;
              }
            }
          }
        }
      }
    }
    // As many pieces as components (face neighbours are one piece, above).
    std::vector<char> seen(std::size_t(n) * n * n, 0);
    std::size_t components = 0;
    for (int w = 0; w < n; ++w) {
      for (int v = 0; v < n; ++v) {
        for (int u = 0; u < n; ++u) {
          auto at = [&](int x, int y, int z) {
            return std::size_t(x) + std::size_t(n) * (y + std::size_t(n) * z);
          };
          if (!in(u, v, w) || seen[at(u, v, w)]) continue;
          ++components;
          std::vector<std::array<int, 3>> todo{{u, v, w}};
          seen[at(u, v, w)] = 1;
          while (!todo.empty()) {
            const auto q = todo.back();
            todo.pop_back();
            for (int a = 0; a < 3; ++a) {
              for (int s = -1; s <= 1; s += 2) {
                auto r = q;
                r[a] += s;
                if (in(r[0], r[1], r[2]) && !seen[at(r[0], r[1], r[2])]) {
                  seen[at(r[0], r[1], r[2])] = 1;
                  todo.push_back(r);
                }
              }
            }
          }
        }
      }
    }
    EXPECT_EQ(pieces.pieces.size(), components) << trial;
    for (std::size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ(pieces.pieces[i].cells, want[i].cells) << trial;
      EXPECT_EQ(pieces.pieces[i].twice_centre, want[i].twice_centre) << trial;
      EXPECT_EQ(pieces.pieces[i].faces, want[i].faces) << trial;
      EXPECT_EQ(pieces.pieces[i].lo, want[i].lo) << trial;
      EXPECT_EQ(pieces.pieces[i].hi, want[i].hi) << trial;
      EXPECT_GT(want[i].cells, 0) << trial;  // no empty piece
    }
  }
}

}  // namespace
}  // namespace pinhole::processing::dividing
