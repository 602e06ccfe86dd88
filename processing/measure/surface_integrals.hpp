#pragma once

// Surface integrals of one patch of oriented triangles (the part of one
// surface that one slab contributes to one object/background interface).
//
// Volume: divergence theorem with the field x - o, i.e. the sum of signed
// tetrahedra (o, a, b, c): V = sum det(a-o, b-o, c-o) / 6. On a closed,
// consistently oriented surface it is exact for any origin o; the origin is
// kept local (the first cube of the patch) to avoid cancellation, and patches
// are moved to a common per-object origin O with the exact translation
//   V(O) = V(o) - (O - o) . S / 6,  S = sum (b - a) x (c - a).
// First moments (for the centroid): divergence theorem with the field
// ((x_i - o_i)^2 / 2) e_i, integrated exactly over each triangle:
//   Q_i = sum N_i / 24 * (a_i^2 + b_i^2 + c_i^2 + a_i b_i + b_i c_i + c_i a_i),
// translated with R_i = sum N_i (a_i + b_i + c_i) / 6 = int (x_i - o_i) n_i dA:
//   Q_i(O) = Q_i(o) - d_i R_i + d_i^2 S_i / 4,  d = O - o.
// Area: sum |N| / 2. Extent: the bounding box of the vertices. Normal spread
// (with the blur correction only): nn_i = sum A n_i^2, so that the integral
// of the normal variance n^T diag(sigma^2) n over the patch is sum sigma_i^2
// nn_i for any axis-aligned blur (the noise-roughness term).
// Level derivatives (a per-object iso, docs/measurement.md "Per-object
// level"): with each vertex's dp/diso, dV = sum N . (dp_a + dp_b + dp_c) / 6
// (dV/dp_v = sum of N / 6 over the triangles at v on a closed surface, the
// origin drops out) and dA = sum n . dN / 2, dN = d(b - a) x (c - a) +
// (b - a) x d(c - a). Both translation-free, so merge() just adds them.
// Everything in double precision.

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>

#include "measure/edge_curvature.hpp"
#include "measure/slab_polygonizer.hpp"

namespace pinhole::processing::mc {

struct PatchSums {
  Vec3 origin;
  double volume = 0;  // about origin
  double area = 0;
  std::array<double, 3> s{}, q{}, r{}, nn{};
  std::array<double, 3> lo{std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity()};
  std::array<double, 3> hi{-std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
  std::uint64_t triangles = 0;
  double dvolume = 0, darea = 0;  // d volume / d iso, d area / d iso (add_level_derivative)
  // Half of the curvature of every edge of the patch's triangles (the other
  // half belongs to the triangle across the edge), kept apart by where the
  // edge lies - inside the slab, in its lower slice, in its upper slice - as
  // the slice edges are only known once the neighbouring slab is measured;
  // summing them in that fixed order keeps the bits independent of arrival order.
  enum CurvatureSource { kInsideSlab, kLowerSlice, kUpperSlice };
  std::array<CurvatureSums, 3> curvature{};
  CurvatureSums curvature_total() const {
    CurvatureSums c = curvature[kInsideSlab];
    c.add(curvature[kLowerSlice]);
    c.add(curvature[kUpperSlice]);
    return c;
  }

  // One triangle's integrals (not its corners' extent: add_extent()). The
  // constant factors are multiplications, and the normal spread (one division)
  // is taken only when the blur correction needs it: this runs for every
  // triangle of every slab.
  template <bool NormalSpread>
  void add_triangle(const Vec3& pa, const Vec3& pb, const Vec3& pc) {
    constexpr double kSixth = 1.0 / 6.0, kFortyEighth = 1.0 / 48.0;
    const double a[3] = {pa.x - origin.x, pa.y - origin.y, pa.z - origin.z};
    const double b[3] = {pb.x - origin.x, pb.y - origin.y, pb.z - origin.z};
    const double c[3] = {pc.x - origin.x, pc.y - origin.y, pc.z - origin.z};
    const double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double ac[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2],
                         ab[0] * ac[1] - ab[1] * ac[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    area += 0.5 * len;
    if constexpr (NormalSpread) {
      if (len > 0) {
        const double half_over_len = 0.5 / len;
        for (int i = 0; i < 3; ++i) nn[i] += n[i] * n[i] * half_over_len;  // A n_i^2
      }
    }
    // det(a, b, c) = a . n, as n = a x b + b x c + c x a.
    volume += (a[0] * n[0] + a[1] * n[1] + a[2] * n[2]) * kSixth;
    for (int i = 0; i < 3; ++i) {
      // a^2 + b^2 + c^2 + ab + bc + ca = ((a + b + c)^2 + a^2 + b^2 + c^2) / 2
      const double t = a[i] + b[i] + c[i];
      s[i] += n[i];
      r[i] += n[i] * t * kSixth;
      q[i] += n[i] * kFortyEighth * (t * t + a[i] * a[i] + b[i] * b[i] + c[i] * c[i]);
    }
    ++triangles;
  }

  // Widens the extent to points: once per vertex of a loop, not per
  // triangle corner. point(i) for i in [0, count), in that order, through
  // locals (the points could alias the bounds, as far as the compiler knows).
  template <class Point>
  void add_extent(int count, Point&& point) {
    std::array<double, 3> l = lo, h = hi;
    for (int i = 0; i < count; ++i) {
      const Vec3& p = point(i);
      l[0] = std::min(l[0], p.x), h[0] = std::max(h[0], p.x);
      l[1] = std::min(l[1], p.y), h[1] = std::max(h[1], p.y);
      l[2] = std::min(l[2], p.z), h[2] = std::max(h[2], p.z);
    }
    lo = l, hi = h;
  }

  // The triangle's share of dvolume and darea, from its vertices' dp/diso.
  void add_level_derivative(const Vec3& pa, const Vec3& pb, const Vec3& pc, const Vec3& da, const Vec3& db,
                            const Vec3& dc) {
    const double ab[3] = {pb.x - pa.x, pb.y - pa.y, pb.z - pa.z};
    const double ac[3] = {pc.x - pa.x, pc.y - pa.y, pc.z - pa.z};
    const double dab[3] = {db.x - da.x, db.y - da.y, db.z - da.z};
    const double dac[3] = {dc.x - da.x, dc.y - da.y, dc.z - da.z};
    const double n[3] = {ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2],
                         ab[0] * ac[1] - ab[1] * ac[0]};
    const double dn[3] = {dab[1] * ac[2] - dab[2] * ac[1] + ab[1] * dac[2] - ab[2] * dac[1],
                          dab[2] * ac[0] - dab[0] * ac[2] + ab[2] * dac[0] - ab[0] * dac[2],
                          dab[0] * ac[1] - dab[1] * ac[0] + ab[0] * dac[1] - ab[1] * dac[0]};
    dvolume += (n[0] * (da.x + db.x + dc.x) + n[1] * (da.y + db.y + dc.y) + n[2] * (da.z + db.z + dc.z)) / 6.0;
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0) darea += 0.5 * (n[0] * dn[0] + n[1] * dn[1] + n[2] * dn[2]) / len;
  }

  // Adds `other` after moving it to this patch's origin.
  void merge(const PatchSums& other) {
    const double d[3] = {origin.x - other.origin.x, origin.y - other.origin.y,
                         origin.z - other.origin.z};
    volume += other.volume - (d[0] * other.s[0] + d[1] * other.s[1] + d[2] * other.s[2]) / 6.0;
    area += other.area;
    for (int i = 0; i < 3; ++i) {
      q[i] += other.q[i] - d[i] * other.r[i] + d[i] * d[i] * other.s[i] / 4.0;
      r[i] += other.r[i] - d[i] * other.s[i] / 2.0;
      s[i] += other.s[i];
      nn[i] += other.nn[i];
      lo[i] = std::min(lo[i], other.lo[i]);
      hi[i] = std::max(hi[i], other.hi[i]);
    }
    triangles += other.triangles;
    dvolume += other.dvolume;
    darea += other.darea;
    for (int i = 0; i < 3; ++i) curvature[i].add(other.curvature[i]);
  }
};

}  // namespace pinhole::processing::mc
