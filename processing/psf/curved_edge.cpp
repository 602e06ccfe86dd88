#include "psf/curved_edge.hpp"

namespace pinhole::processing::psf {

namespace {

Vec3 times(const Mat3& m, const Vec3& v) {
  Vec3 out{};
  for (std::size_t i = 0; i < 3; ++i) out[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
  return out;
}

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Mat3 product(const Mat3& a, const Mat3& b) {
  Mat3 out{};
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
  return out;
}

Vec3 tangential_axis(const Vec3& n, int axis) {
  Vec3 t{};
  for (std::size_t i = 0; i < 3; ++i) t[i] = (int(i) == axis ? 1.0 : 0.0) - n[std::size_t(axis)] * n[i];
  return t;
}

}  // namespace

CurvedEdge curved_edge(const Vec3& n, const Mat3& k, const Vec3& blur, int axis) {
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
  const Mat3 kc = product(k, ct);
  const Mat3 kckc = product(kc, kc);
  const double trace = kc[0][0] + kc[1][1] + kc[2][2];
  const double trace2 = kckc[0][0] + kckc[1][1] + kckc[2][2];
  Vec3 a{};
  for (std::size_t i = 0; i < 3; ++i) a[i] = u[i] / sn2;
  const Vec3 ka = times(k, a);
  const double alpha = dot(a, ka);
  const double beta = dot(ka, times(ct, ka));
  e.shift = 0.5 * trace + 0.25 * alpha * sn2;
  e.variance = sn2 + 0.5 * trace2 - 0.5 * beta * sn2 - 0.5 * alpha * trace * sn2 - 0.625 * alpha * alpha * sn2 * sn2;
  const Vec3 te = tangential_axis(n, axis);
  const Vec3 kte = times(k, te);
  e.line_cross = dot(kte, u);
  e.line_square = dot(kte, times(st, kte));
  return e;
}

double line_curvature(const Vec3& n, const Mat3& k, int axis) {
  const Vec3 te = tangential_axis(n, axis);
  return dot(te, times(k, te));
}

}  // namespace pinhole::processing::psf
