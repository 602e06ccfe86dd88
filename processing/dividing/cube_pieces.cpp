#include "dividing/cube_pieces.hpp"

#include <algorithm>

namespace pinhole::processing::dividing {

namespace {

std::int32_t root_of(std::vector<std::int32_t>& parent, std::int32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

void join(std::vector<std::int32_t>& parent, std::int32_t a, std::int32_t b) {
  a = root_of(parent, a);
  b = root_of(parent, b);
  if (a == b) return;
  if (a < b) std::swap(a, b);
  parent[a] = b;  // the smaller line is the root: pieces come out in line order
}

}  // namespace

void CubePieces::find(std::span<const LineRun> runs, int n) {
  const int lines = n * n;
  parent.resize(std::size_t(lines));
  line_piece.assign(std::size_t(lines), 0);
  pieces.clear();
  for (int t = 0; t < lines; ++t) parent[t] = t;
  for (int w = 0; w < n; ++w) {
    for (int v = 0; v < n; ++v) {
      const int t = v + n * w;
      if (runs[t].empty()) continue;
      if (v > 0 && overlap(runs[t], runs[t - 1]) > 0) join(parent, t, t - 1);
      if (w > 0 && overlap(runs[t], runs[t - n]) > 0) join(parent, t, t - n);
    }
  }
  // Number the roots in line order, then add each line's cells to its piece.
  for (int t = 0; t < lines; ++t) {
    if (runs[t].empty()) continue;
    const std::int32_t r = root_of(parent, t);
    if (r == t) {
      line_piece[t] = std::uint16_t(pieces.size());
      PieceStats s;
      s.lo = {n, n, n};
      pieces.push_back(s);
    } else {
      line_piece[t] = line_piece[r];
    }
  }
  for (int w = 0; w < n; ++w) {
    for (int v = 0; v < n; ++v) {
      const int t = v + n * w;
      const LineRun r = runs[t];
      // Towards the next line in y and in z: the cells either has that the other lacks.
      for (int axis = 1; axis <= 2; ++axis) {
        if (axis == 1 ? v == n - 1 : w == n - 1) continue;
        const int u = axis == 1 ? t + 1 : t + n;
        const LineRun o = runs[u];
        const int common = overlap(r, o);
        if (!r.empty()) pieces[line_piece[t]].faces[axis] += r.length() - common;
        if (!o.empty()) pieces[line_piece[u]].faces[axis] += o.length() - common;
      }
      if (r.empty()) continue;
      PieceStats& p = pieces[line_piece[t]];
      const int len = r.length();
      p.cells += len;
      p.twice_centre[0] += std::int64_t(r.end) * r.end - std::int64_t(r.begin) * r.begin;
      p.twice_centre[1] += std::int64_t(len) * (2 * v + 1);
      p.twice_centre[2] += std::int64_t(len) * (2 * w + 1);
      p.lo = {std::min(p.lo[0], int(r.begin)), std::min(p.lo[1], v), std::min(p.lo[2], w)};
      p.hi = {std::max(p.hi[0], int(r.end)), std::max(p.hi[1], v + 1), std::max(p.hi[2], w + 1)};
      // Along x the run has one outside neighbour in the cube unless it fills the line.
      if (len < n) ++p.faces[0];
    }
  }
}

}  // namespace pinhole::processing::dividing
