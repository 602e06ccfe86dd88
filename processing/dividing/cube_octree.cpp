#include "dividing/cube_octree.hpp"

#include <algorithm>
#include <cmath>

namespace pinhole::processing::dividing {

namespace {

using Value = std::int64_t;

// The smallest integer v with v >= x (x = iso times a power of two: exact);
// clamped far outside the values' range.
Value first_integer_at_or_above(double x) {
  if (!(x > -1.0)) return -1;
  if (x > 4.0e18) return Value(4e18);
  return Value(std::ceil(x));
}

// Corner k of the child at lattice offset `base` in a 3 x 3 x 3 lattice.
constexpr int kCornerOffset[8] = {0, 1, 3, 4, 9, 10, 12, 13};
constexpr int kChildBase[8] = {0, 1, 3, 4, 9, 10, 12, 13};

class Divider {
 public:
  Divider(int n, double iso, std::span<LineRun> runs)
      : n_(n),
        in_(first_integer_at_or_above(iso * double(n) * double(n) * double(n))),
        centre_in_(first_integer_at_or_above(8.0 * iso * double(n) * double(n) * double(n))),
        runs_(runs) {}

  // A cube whose corners straddle: edge s >= 2 cells at cell (u0, v0, w0),
  // corner values c (scale n^3, corner b = x + 2 y + 4 z).
  void divide(int u0, int v0, int w0, int s, const Value (&c)[8]) {
    // The 3 x 3 x 3 lattice of the children's corners (index x + 3 y + 9 z):
    // midpoints of edges, faces and body are means of 2, 4 and 8 corners,
    // exact integers (they lie on the n-grid, where the scaled interpolant is
    // an integer; values are >= 0, so the shift is a division).
    Value g[27];
    for (int b = 0; b < 8; ++b) g[(b & 1) * 2 + (b & 2) * 3 + (b & 4) * 18 / 4] = c[b];
    for (int z = 0; z <= 18; z += 18) {
      for (int y = 0; y <= 6; y += 6) g[1 + y + z] = (g[y + z] + g[2 + y + z]) >> 1;
      for (int x = 0; x <= 2; ++x) g[x + 3 + z] = (g[x + z] + g[x + 6 + z]) >> 1;
    }
    for (int xy = 0; xy < 9; ++xy) g[xy + 9] = (g[xy] + g[xy + 18]) >> 1;
    const int h = s / 2;
    for (int child = 0; child < 8; ++child) {
      const Value* base = g + kChildBase[child];
      Value cc[8];
      for (int k = 0; k < 8; ++k) cc[k] = base[kCornerOffset[k]];
      const int u = u0 + (child & 1) * h, v = v0 + ((child >> 1) & 1) * h,
                w = w0 + (child >> 2) * h;
      if (h == 1) {
        // A smallest cube: in when its centre is, the mean of its corners
        // (which decides the uniform ones the same way).
        Value sum = 0;
        for (Value x : cc) sum += x;
        if (sum >= centre_in_) fill(u, v, w, 1);
        continue;
      }
      int in = 0;
      for (Value x : cc) in += x >= in_;
      if (in == 8) {
        fill(u, v, w, h);
      } else if (in > 0) {
        divide(u, v, w, h, cc);
      }
    }
  }

  // The whole cube when it is also the smallest (levels 0).
  void decide_whole(const Value (&c)[8]) {
    Value sum = 0;
    for (Value x : c) sum += x;
    if (sum >= centre_in_) fill(0, 0, 0, 1);
  }

 private:
  void fill(int u0, int v0, int w0, int s) {
    for (int w = w0; w < w0 + s; ++w) {
      for (int v = v0; v < v0 + s; ++v) {
        LineRun& r = runs_[std::size_t(v) + std::size_t(n_) * w];
        if (r.empty()) {
          r.begin = std::uint8_t(u0);
          r.end = std::uint8_t(u0 + s);
        } else {
          r.begin = std::min(r.begin, std::uint8_t(u0));
          r.end = std::max(r.end, std::uint8_t(u0 + s));
        }
      }
    }
  }

  int n_;
  Value in_;         // a corner is in at or above this (iso at scale n^3)
  Value centre_in_;  // a smallest cube is in when its corners sum to this
  std::span<LineRun> runs_;
};

}  // namespace

void divide_cube(const CubeCorners& corners, double iso, int levels, std::span<LineRun> runs) {
  const int n = 1 << levels;
  std::fill(runs.begin(), runs.end(), LineRun{});
  const std::int64_t scale = std::int64_t(n) * n * n;
  Value c[8];
  for (int b = 0; b < 8; ++b) c[b] = Value(corners[b]) * scale;
  Divider divider(n, iso, runs);
  if (n == 1) {
    divider.decide_whole(c);
  } else {
    divider.divide(0, 0, 0, n, c);
  }
}

std::int64_t centre_value_scaled(const CubeCorners& corners, int n, int u, int v, int w) {
  const std::int64_t d = 2 * n, p = 2 * u + 1, q = 2 * v + 1, r = 2 * w + 1;
  std::int64_t value = 0;
  for (int b = 0; b < 8; ++b) {
    const std::int64_t wx = (b & 1) ? p : d - p, wy = (b & 2) ? q : d - q, wz = (b & 4) ? r : d - r;
    value += corners[b] * wx * wy * wz;
  }
  return value;
}

}  // namespace pinhole::processing::dividing
