#include "pinhole/sim/ellipsoid_blur.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "pinhole/sim/quadrature.hpp"

namespace pinhole::sim {

namespace {
constexpr double kCutoffSigmas = 6.0;  // Gaussian tail beyond this: < 1e-9
}

double blurred_ball(double r, double radius, double sigma) {
  r = std::abs(r);
  const double s2 = sigma * std::sqrt(2.0);
  const double term1 = 0.5 * (std::erf((radius - r) / s2) + std::erf((radius + r) / s2));
  const double x = radius * r / (sigma * sigma);
  double term2;
  if (x < 20.0) {
    // sigma/(r sqrt(2 pi)) [e^-(R-r)^2/2s^2 - e^-(R+r)^2/2s^2], rewritten without the 1/r
    // cancellation: = 2R/(sigma sqrt(2 pi)) * sinh(x)/x * e^-(R^2+r^2)/2s^2.
    const double shx = x < 1e-8 ? 1.0 : std::sinh(x) / x;
    term2 = 2.0 * radius / (sigma * std::sqrt(2.0 * M_PI)) * shx *
            std::exp(-(radius * radius + r * r) / (2.0 * sigma * sigma));
  } else {
    const double dm = (radius - r) / sigma, dp = (radius + r) / sigma;
    term2 = sigma / (r * std::sqrt(2.0 * M_PI)) *
            (std::exp(-0.5 * dm * dm) - std::exp(-0.5 * dp * dp));
  }
  return std::clamp(term1 - term2, 0.0, 1.0);
}

BlurredEllipsoid::BlurredEllipsoid(const Vec3& centre_um, const Mat3& rotation,
                                   const Vec3& semi_axes_um, const PsfSigmas& psf)
    : centre_(centre_um) {
  if (!(psf.lateral_um > 0 && psf.axial_um > 0)) throw std::invalid_argument("PSF sigma must be > 0");
  for (double a : semi_axes_um) {
    if (!(a > 0)) throw std::invalid_argument("ellipsoid semi-axes must be > 0");
  }
  z_scale_ = psf.lateral_um / psf.axial_um;
  sigma_t_ = psf.lateral_um;
  const Mat3 t = diagonal({1.0, 1.0, z_scale_});
  centre_t_ = t * centre_um;
  // Shape matrix of the transformed ellipsoid: inverse quadratic form S = T R A^2 R^T T^T,
  // whose eigenvalues are the squared semi-axes.
  const Vec3 a2{semi_axes_um[0] * semi_axes_um[0], semi_axes_um[1] * semi_axes_um[1],
                semi_axes_um[2] * semi_axes_um[2]};
  const Mat3 shape_true = rotation * diagonal(a2) * transpose(rotation);
  const Mat3 shape_t = t * shape_true * t;
  const SymmetricEigen eig = symmetric_eigen(shape_t);
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int i, int j) { return eig.values[i] > eig.values[j]; });
  for (int k = 0; k < 3; ++k) {
    axes_t_[k] = std::sqrt(std::max(eig.values[order[k]], 1e-30));
    for (int row = 0; row < 3; ++row) frame_t_[row][k] = eig.vectors[row][order[k]];
  }
  // Box: the ellipsoid's half-extent along each axis plus the PSF's reach.
  const double psf_sigma[3] = {psf.lateral_um, psf.lateral_um, psf.axial_um};
  for (int k = 0; k < 3; ++k) reach_[k] = std::sqrt(shape_true[k][k]) + kCutoffSigmas * psf_sigma[k];

  const double max_curvature = axes_t_[0] / (axes_t_[2] * axes_t_[2]);
  if (sigma_t_ * max_curvature >= 0.25) {
    // Small against the PSF: integrate. Nodes per axis grow with size/sigma so the
    // Gaussian is resolved across the object.
    const int n = std::clamp(static_cast<int>(std::ceil(3.0 * axes_t_[0] / sigma_t_)) + 6, 8, 48);
    const QuadratureRule radial = gauss_legendre(n);
    const QuadratureRule polar = gauss_legendre(n);
    const int n_phi = 2 * n;
    const double volume_factor = axes_t_[0] * axes_t_[1] * axes_t_[2];
    for (int i = 0; i < n; ++i) {
      const double r = 0.5 * (radial.nodes[i] + 1.0);  // [0, 1]
      const double wr = 0.5 * radial.weights[i] * r * r;
      for (int j = 0; j < n; ++j) {
        const double mu = polar.nodes[j];
        const double st = std::sqrt(1.0 - mu * mu);
        for (int k = 0; k < n_phi; ++k) {
          const double phi = 2.0 * M_PI * (k + 0.5) / n_phi;
          const Vec3 unit{r * st * std::cos(phi), r * st * std::sin(phi), r * mu};
          const Vec3 local{axes_t_[0] * unit[0], axes_t_[1] * unit[1], axes_t_[2] * unit[2]};
          quadrature_.push_back(
              {frame_t_ * local, volume_factor * wr * polar.weights[j] * (2.0 * M_PI / n_phi)});
        }
      }
    }
  }
}

double BlurredEllipsoid::value(const Vec3& p_um, double scale) const {
  const Vec3 y{p_um[0], p_um[1], p_um[2] * z_scale_};
  // kE blurred by sigma at y equals E blurred by sigma/k at c + (y - c)/k.
  const Vec3 rel = (1.0 / scale) * (y - centre_t_);
  const double sigma = sigma_t_ / scale;
  if (!quadrature_.empty()) return quadrature_value(rel, sigma);
  const Vec3 local{frame_t_[0][0] * rel[0] + frame_t_[1][0] * rel[1] + frame_t_[2][0] * rel[2],
                   frame_t_[0][1] * rel[0] + frame_t_[1][1] * rel[1] + frame_t_[2][1] * rel[2],
                   frame_t_[0][2] * rel[0] + frame_t_[1][2] * rel[1] + frame_t_[2][2] * rel[2]};
  return surface_value(local, sigma);
}

double BlurredEllipsoid::surface_value(const Vec3& local, double sigma) const {
  const Vec3& e = axes_t_;
  const double s = std::sqrt((local[0] / e[0]) * (local[0] / e[0]) +
                             (local[1] / e[1]) * (local[1] / e[1]) +
                             (local[2] / e[2]) * (local[2] / e[2]));
  // The distance to the surface is at least e_min |s - 1| (the map to the unit ball
  // shrinks lengths by at most 1/e_min).
  const double cutoff = kCutoffSigmas * sigma;
  if (e[2] * std::abs(s - 1.0) > cutoff) return s < 1.0 ? 1.0 : 0.0;

  // Nearest surface point: x_i = e_i^2 y_i / (t + e_i^2) with F(t) = sum (e_i y_i/(t+e_i^2))^2 = 1.
  // F is convex and decreasing on (-e_min^2, inf); Newton from a point where F >= 0
  // approaches the root monotonically from the left.
  double y[3];
  for (int i = 0; i < 3; ++i) y[i] = std::max(std::abs(local[i]), 1e-12 * e[i]);
  double t = -1e300;
  for (int i = 0; i < 3; ++i) t = std::max(t, e[i] * y[i] - e[i] * e[i]);
  for (int iteration = 0; iteration < 100; ++iteration) {
    double f = -1.0, df = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double q = e[i] * y[i] / (t + e[i] * e[i]);
      f += q * q;
      df -= 2.0 * q * q / (t + e[i] * e[i]);
    }
    if (f <= 1e-15) break;
    const double step = f / df;
    t -= step;
    if (std::abs(step) <= 1e-15 * (std::abs(t) + e[2] * e[2])) break;
  }
  double x[3], distance2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    x[i] = e[i] * e[i] * y[i] / (t + e[i] * e[i]);
    distance2 += (y[i] - x[i]) * (y[i] - x[i]);
  }
  const double depth = (s < 1.0 ? 1.0 : -1.0) * std::sqrt(distance2);  // > 0 inside

  // Mean curvature of the implicit surface sum x_i^2/e_i^2 = 1 at x:
  // H = (|g|^2 tr(Hs) - g^T Hs g) / (2 |g|^3) with g_i = x_i/e_i^2, Hs = diag(1/e_i^2).
  double g2 = 0.0, trace = 0.0, ghg = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double g = x[i] / (e[i] * e[i]);
    const double h = 1.0 / (e[i] * e[i]);
    g2 += g * g;
    trace += h;
    ghg += g * g * h;
  }
  const double mean_curvature = (g2 * trace - ghg) / (2.0 * g2 * std::sqrt(g2));
  const double radius = 1.0 / mean_curvature;
  return blurred_ball(radius - depth, radius, sigma);
}

double BlurredEllipsoid::quadrature_value(const Vec3& rel, double sigma) const {
  const double inv2s2 = 1.0 / (2.0 * sigma * sigma);
  const double norm = std::pow(2.0 * M_PI * sigma * sigma, -1.5);
  const double cutoff2 = (kCutoffSigmas * sigma) * (kCutoffSigmas * sigma);
  double sum = 0.0;
  for (const Node& node : quadrature_) {
    const Vec3 d = rel - node.offset;
    const double r2 = dot(d, d);
    if (r2 < cutoff2) sum += node.weight * std::exp(-r2 * inv2s2);
  }
  return std::clamp(sum * norm, 0.0, 1.0);
}

}  // namespace pinhole::sim
