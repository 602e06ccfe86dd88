#pragma once

// Local curvature of the mesh, edge by edge, and the blur shift it implies.
//
// A Gaussian blur of covariance S moves the half-maximum surface of a curved
// object along its normal n by
//   delta = tr(K C) / 2,   C = P S P - (P S n)(P S n)^T / (n^T S n),
// K the shape operator (positive where convex), P = I - n n^T: C is the
// tangential covariance of the blur given its normal component. For an
// isotropic blur delta = sigma^2 H; for the confocal PSF (axial sigma ~3x the
// lateral one) the tangential variances dominate, which the sphere-equivalent
// sigma_n^2 H misses on elongated objects.
//
// On a triangle mesh the integrated shape operator is carried by the edges:
// edge e with signed dihedral angle theta_e (convex > 0) and length |e|
// contributes theta_e |e| b b^T, b the unit vector across the edge in the
// tangent plane (Cohen-Steiner & Morvan). Hence, with no pointwise estimate of
// K (which would be noisy on a marching-cubes mesh):
//   integral of (k1 + k2) dA = sum theta_e |e|,
//   integral of delta dA     = sum theta_e |e| (b^T C b) / 2.
// Both are first order in the mesh's wiggles, which cancel in the sums.

#include <array>
#include <cmath>

#include "measure/slab_polygonizer.hpp"

namespace pinhole::processing::mc {

// Integrals over the surface around one edge (or a set of them).
// Symmetric 3x3 tensors as xx, yy, zz, xy, xz, yz.
using Sym3 = std::array<double, 6>;
inline double contract(const Sym3& a, const Sym3& b) {  // tr(a b)
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5]);
}

struct CurvatureSums {
  double mean_curvature = 0;  // integral of k1 + k2 (= 2H) dA
  double shift = 0;           // integral of the blur shift delta dA (um^3)
  Sym3 shape{};               // integral of the shape operator K dA (world axes)
  // Chord geometry of the triangles: sum over triangles of A/24 sum_edges e e^T.
  // tr(K chords) is the volume between the triangles and the curved surface
  // through their vertices (linear interpolation of a quadratic: the gap
  // integrates to A/24 sum_edges e^T K e over a triangle).
  Sym3 chords{};
  void add(const CurvatureSums& o) {
    mean_curvature += o.mean_curvature;
    shift += o.shift;
    for (int i = 0; i < 6; ++i) {
      shape[i] += o.shape[i];
      chords[i] += o.chords[i];
    }
  }
  void scale(double f) {
    mean_curvature *= f;
    shift *= f;
    for (int i = 0; i < 6; ++i) {
      shape[i] *= f;
      chords[i] *= f;
    }
  }
};

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 unit(const Vec3& a) {
  const double len = std::sqrt(dot(a, a));
  return len > 0 ? Vec3{a.x / len, a.y / len, a.z / len} : Vec3{};
}

// Edge from `a` to `b`; n1 = unit normal of the triangle that runs a -> b,
// n2 = of the one that runs b -> a (outward normals, consistent orientation).
// blur_variance = the diagonal of S (um^2). Degenerate triangles (zero
// normal) contribute nothing.
inline CurvatureSums edge_curvature(const Vec3& a, const Vec3& b, const Vec3& n1, const Vec3& n2,
                                    const std::array<double, 3>& blur_variance) {
  const Vec3 d = sub(b, a);
  const double length = std::sqrt(dot(d, d));
  const Vec3 sum{n1.x + n2.x, n1.y + n2.y, n1.z + n2.z};
  if (length == 0 || dot(n1, n1) == 0 || dot(n2, n2) == 0 || dot(sum, sum) == 0) return {};
  const Vec3 e{d.x / length, d.y / length, d.z / length};
  const double theta = std::atan2(dot(cross(n1, n2), e), dot(n1, n2));
  const Vec3 n = unit(sum);
  const Vec3 across = unit(cross(n, e));
  const auto& s = blur_variance;
  const double snn = s[0] * n.x * n.x + s[1] * n.y * n.y + s[2] * n.z * n.z;
  const double sbb = s[0] * across.x * across.x + s[1] * across.y * across.y +
                     s[2] * across.z * across.z;
  const double sbn = s[0] * across.x * n.x + s[1] * across.y * n.y + s[2] * across.z * n.z;
  const double conditional = snn > 0 ? sbb - sbn * sbn / snn : sbb;
  const double w = theta * length;
  return {w, 0.5 * w * conditional,
          Sym3{w * across.x * across.x, w * across.y * across.y, w * across.z * across.z,
               w * across.x * across.y, w * across.x * across.z, w * across.y * across.z},
          Sym3{}};
}

// A/24 sum_edges e e^T of triangle (a, b, c).
inline Sym3 triangle_chords(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = cross(sub(b, a), sub(c, a));
  const double w = 0.5 * std::sqrt(dot(n, n)) / 24;
  Sym3 t{};
  for (const Vec3& e : {sub(b, a), sub(c, b), sub(a, c)}) {
    t[0] += w * e.x * e.x;
    t[1] += w * e.y * e.y;
    t[2] += w * e.z * e.z;
    t[3] += w * e.x * e.y;
    t[4] += w * e.x * e.z;
    t[5] += w * e.y * e.z;
  }
  return t;
}

}  // namespace pinhole::processing::mc
