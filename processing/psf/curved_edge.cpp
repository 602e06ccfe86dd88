#include "psf/curved_edge.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace pinhole::processing::psf {

namespace {

Vec3 times(const Mat3& m, const Vec3& v) {
  Vec3 out{};
  for (std::size_t i = 0; i < 3; ++i) out[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
  return out;
}

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Vec3 tangential_axis(const Vec3& n, int axis) {
  Vec3 t{};
  for (std::size_t i = 0; i < 3; ++i)
    t[i] = (int(i) == axis ? 1.0 : 0.0) - n[std::size_t(axis)] * n[i];
  return t;
}

// A symmetric 2 x 2 matrix's eigenvalues (first the larger) and the angle of
// the first's eigenvector.
void eigen2(double a, double b, double d, double& e1, double& e2, double& angle) {
  const double mean = 0.5 * (a + d), r = std::hypot(0.5 * (a - d), b);
  e1 = mean + r;
  e2 = mean - r;
  angle = 0.5 * std::atan2(2 * b, a - d);
}

using Mat2 = std::array<std::array<double, 2>, 2>;

Mat2 rotation(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {{{c, -s}, {s, c}}};
}

Mat2 mul(const Mat2& a, const Mat2& b) {
  Mat2 out{};
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t j = 0; j < 2; ++j) out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
  return out;
}

Mat2 transpose(const Mat2& a) {
  return {{{a[0][0], a[1][0]}, {a[0][1], a[1][1]}}};
}

// Probabilists' Gauss-Hermite, 8 points (the positive half; symmetric).
constexpr double kNodes[4] = {0.5390798113513751, 1.6365190424351082, 2.8024858612875416,
                              4.1445471861258945};
constexpr double kWeights[4] = {0.37301225767907736, 0.11723990766175905, 0.009635220120788268,
                                0.00011261453837536763};

}  // namespace

CurvedEdge curved_edge(const Vec3& n, const Mat3& k, const Vec3& blur, int axis, int quadrature) {
  CurvedEdge e;
  Vec3 sn{};  // Sigma n
  for (std::size_t i = 0; i < 3; ++i) sn[i] = blur[i] * n[i];
  const double sn2 = dot(n, sn);
  e.normal_variance = sn2;
  if (!(sn2 > 0)) return e;
  Vec3 u{};  // P Sigma n
  for (std::size_t i = 0; i < 3; ++i) u[i] = sn[i] - n[i] * sn2;
  Mat3 st{}, ct{};  // P Sigma P, and C_t = P Sigma P - u u^T / sigma_n^2
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) {
      st[i][j] = (i == j ? blur[i] : 0.0) - n[i] * sn[j] - sn[i] * n[j] + n[i] * n[j] * sn2;
      ct[i][j] = st[i][j] - u[i] * u[j] / sn2;
    }
  // A basis of the tangent plane: the axis least along n, made orthogonal.
  int least = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(n[std::size_t(i)]) < std::abs(n[std::size_t(least)])) least = i;
  Vec3 b1 = tangential_axis(n, least);
  const double norm = std::sqrt(dot(b1, b1));
  for (double& x : b1) x /= norm;
  const Vec3 b2{n[1] * b1[2] - n[2] * b1[1], n[2] * b1[0] - n[0] * b1[2],
                n[0] * b1[1] - n[1] * b1[0]};
  const Vec3 basis[2] = {b1, b2};
  Mat2 c2{}, k2{};
  double a2[2] = {};
  for (std::size_t i = 0; i < 2; ++i) {
    a2[i] = dot(basis[i], u) / sn2;
    for (std::size_t j = 0; j < 2; ++j) {
      c2[i][j] = dot(basis[i], times(ct, basis[j]));
      k2[i][j] = dot(basis[i], times(k, basis[j]));
    }
  }
  // S = C_t^(1/2), then M = S K S = R diag(l1, l2) R^T, L = S R.
  double c_big = 0, c_small = 0, angle = 0;
  eigen2(c2[0][0], c2[0][1], c2[1][1], c_big, c_small, angle);
  const Mat2 q = rotation(angle);
  const Mat2 root{{{std::sqrt(std::max(c_big, 0.0)), 0}, {0, std::sqrt(std::max(c_small, 0.0))}}};
  const Mat2 s = mul(mul(q, root), transpose(q));
  const Mat2 m = mul(mul(s, k2), s);
  double m1 = 0, m2 = 0;
  eigen2(m[0][0], 0.5 * (m[0][1] + m[1][0]), m[1][1], m1, m2, angle);
  Mat2 r = rotation(angle);
  if (std::abs(m2) > std::abs(m1)) {  // the dominant first
    std::swap(m1, m2);
    r = mul(r, Mat2{{{0, 1}, {1, 0}}});
  }
  const Mat2 l = mul(s, r);
  const double ka[2] = {k2[0][0] * a2[0] + k2[0][1] * a2[1], k2[1][0] * a2[0] + k2[1][1] * a2[1]};
  e.alpha = a2[0] * ka[0] + a2[1] * ka[1];
  e.l1 = m1;
  e.l2 = m2;
  e.g1 = l[0][0] * ka[0] + l[1][0] * ka[1];
  e.g2 = l[0][1] * ka[0] + l[1][1] * ka[1];
  // The dominant direction integrated when its terms reach 1 % of the variance.
  e.quadrature =
      quadrature >= 0 ? quadrature == 1 : 0.5 * m1 * m1 > 0.01 * sn2 || e.g1 * e.g1 > 0.01;
  const Vec3 te = tangential_axis(n, axis);
  const Vec3 kte = times(k, te);
  e.line_cross = dot(kte, u);
  e.line_square = dot(kte, times(st, kte));
  return e;
}

ProfilePoint CurvedEdge::at_depth(double c, double extra_variance, double excess) const {
  ProfilePoint out;
  const double inv_sqrt2pi = 1 / std::sqrt(2 * std::numbers::pi);
  auto node = [&](double xi, double weight) {
    double p = 1, rhs = 0, gv = 0, v0 = 0;
    if (quadrature) {
      p = std::max(1 + g1 * xi, 0.1);
      rhs = c - 0.5 * (l1 * xi * xi + l2);
      gv = g2 * g2;
      v0 = 0.5 * l2 * l2;
    } else {
      rhs = c - 0.5 * (l1 + l2);
      gv = g1 * g1 + g2 * g2;
      v0 = 0.5 * (l1 * l1 + l2 * l2);
    }
    // x p + alpha x^2 / 2 = rhs, the root through 0 (rationalised for alpha
    // -> 0). Without one the depth lies beyond the parabola's vertex, where
    // X + alpha X^2 / 2 never reaches: the far tail, 0 (convex) or 1.
    const double disc = p * p + 2 * alpha * rhs;
    if (!(disc > 0)) {
      out.f += alpha > 0 ? 0.0 : weight;
      return;
    }
    const double x = 2 * rhs / (p + std::sqrt(disc));
    // The slope p + alpha x = sqrt(disc); near the vertex the expansion in
    // the small terms fails, so it is held at half the slope at the surface.
    const double slope = std::max(std::sqrt(disc), 0.5 * p);
    const double var =
        std::max(normal_variance + (gv * x * x + v0) / (slope * slope) + extra_variance,
                 0.25 * normal_variance);
    const double sd = std::sqrt(var);
    const double z = (1 + gv) * x / sd, z2 = z * z;
    if (z2 > 49) {  // 7 sigma out: the plateau or the background
      out.f += z > 0 ? weight : 0.0;
      return;
    }
    const double phi = std::exp(-0.5 * z2) * inv_sqrt2pi;
    const double he3 = z * (z2 - 3), he4 = z2 * z2 - 6 * z2 + 3;
    out.f += weight * (0.5 * std::erfc(-z / std::sqrt(2.0)) - excess / 24 * phi * he3);
    out.df_dc += weight * phi * (1 + excess / 24 * he4) * (1 + gv) / (slope * sd);
    out.df_dexcess -= weight * phi * he3 / 24;
  };
  if (!(normal_variance > 0)) {
    out.f = c > 0 ? 1 : 0;
    return out;
  }
  if (!quadrature) {
    node(0, 1);
    return out;
  }
  // Far out in the plateau or the background every node says so: the
  // quadrature's widest reach (its outermost node's terms) is within 4 of
  // the profile's widths there.
  const double reach = 0.5 * std::abs(l1) * kNodes[3] * kNodes[3] + std::abs(l2);
  const double far = std::abs(c) - reach;
  if (far > 0 && far * far > 49 * (normal_variance + extra_variance) * (1 + 4 * std::abs(g1)) *
                                 (1 + 4 * std::abs(g1))) {
    out.f = c > 0 ? 1 : 0;
    return out;
  }
  for (int i = 0; i < 4; ++i) {
    node(kNodes[i], kWeights[i]);
    node(-kNodes[i], kWeights[i]);
  }
  return out;
}

double CurvedEdge::shift() const {
  double c = 0.5 * (l1 + l2);
  if (!quadrature) return c;
  for (int i = 0; i < 4; ++i) {
    const ProfilePoint p = at_depth(c);
    if (!(p.df_dc > 0)) break;
    c -= (p.f - 0.5) / p.df_dc;
  }
  return c;
}

double line_curvature(const Vec3& n, const Mat3& k, int axis) {
  const Vec3 te = tangential_axis(n, axis);
  return dot(te, times(k, te));
}

}  // namespace pinhole::processing::psf
