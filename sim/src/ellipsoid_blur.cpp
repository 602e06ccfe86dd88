#include "pinhole/sim/ellipsoid_blur.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "pinhole/sim/quadrature.hpp"

namespace pinhole::sim {

namespace {
constexpr double kCutoffSigmas = 6.0;  // Gaussian tail beyond this: < 1e-9
// Surface mode while sigma * (largest curvature) stays below this; exact integration above.
constexpr double kSurfaceModeLimit = 0.25;

const QuadratureRule& exact_rule() {
  static const QuadratureRule rule = gauss_legendre(28);
  return rule;
}

// erf(x) from a table of Taylor expansions: nodes every 1/32 on [0, 6], each
// with erf's first eight Taylor coefficients there (erf^(m)(x) = (2/sqrt(pi))
// (-1)^(m-1) H_(m-1)(x) exp(-x^2), H the physicists' Hermite polynomials), so
// |x - node| <= 1/64 and the degree-7 remainder is below 1e-16: within a few
// units in the last place of std::erf, at a fraction of its cost (no exp, no
// division, no branch but the range). Beyond 6, erf is 1 in double precision.
class ErfTable {
 public:
  static constexpr int kPerUnit = 32;
  static constexpr int kNodes = 6 * kPerUnit + 1;
  static constexpr int kTerms = 8;

  ErfTable() {
    for (int k = 0; k < kNodes; ++k) {
      const double x = static_cast<double>(k) / kPerUnit;
      double* c = coefficients_ + k * kTerms;
      c[0] = std::erf(x);
      // H_0 = 1, H_1 = 2x, H_(n+1) = 2x H_n - 2n H_(n-1).
      const double g = 2.0 / std::sqrt(M_PI) * std::exp(-x * x);
      double h_prev = 0.0, h = 1.0, factorial = 1.0;
      for (int m = 1; m < kTerms; ++m) {
        factorial *= m;
        c[m] = ((m - 1) % 2 == 0 ? 1.0 : -1.0) * g * h / factorial;
        const double h_next = 2.0 * x * h - 2.0 * (m - 1) * h_prev;
        h_prev = h;
        h = h_next;
      }
    }
  }

  double operator()(double x) const {
    const double a = std::abs(x);
    if (!(a < 6.0)) return std::isnan(x) ? x : (x < 0 ? -1.0 : 1.0);
    const int k = static_cast<int>(a * kPerUnit + 0.5);
    const double d = a - static_cast<double>(k) * (1.0 / kPerUnit);
    const double* c = coefficients_ + k * kTerms;
    // Estrin's scheme: shorter dependency chains than Horner.
    const double d2 = d * d, d4 = d2 * d2;
    const double v = (c[0] + c[1] * d) + (c[2] + c[3] * d) * d2 +
                     ((c[4] + c[5] * d) + (c[6] + c[7] * d) * d2) * d4;
    return x < 0 ? -v : v;
  }

 private:
  alignas(64) double coefficients_[kNodes * kTerms];
};

const ErfTable& erf_table() {
  static const ErfTable table;
  return table;
}

// E[Phi(delta - (k1 a^2 + k2 b^2)/2)] - E[Phi(delta - h (a^2 + b^2)/2)], h = (k1 + k2)/2,
// over standard normal a, b: how much a paraboloid with principal curvatures k1, k2
// (in units of 1/sigma) differs from the umbilic one with the same mean curvature.
double anisotropy_correction(double delta, double k1, double k2) {
  // 10-point Gauss-Hermite (probabilists'), symmetric: nodes and weights for x >= 0.
  static constexpr double x2[5] = {0.4849357075154977 * 0.4849357075154977,
                                   1.465989094391158 * 1.465989094391158,
                                   2.484325841638955 * 2.484325841638955,
                                   3.581823483551927 * 3.581823483551927,
                                   4.859462828332312 * 4.859462828332312};
  static constexpr double w[5] = {0.3446423349320191, 0.1354837029802677, 0.01911158050077029,
                                  7.58070934312218e-4, 4.310652630718287e-6};
  const ErfTable& erf = erf_table();
  const double h = 0.5 * (k1 + k2);
  // Phi(t) = (1 + erf(t / sqrt 2)) / 2; the 1/2s cancel in the difference.
  const double d = delta * M_SQRT1_2, c1 = 0.5 * k1 * M_SQRT1_2, c2 = 0.5 * k2 * M_SQRT1_2,
               ch = 0.5 * h * M_SQRT1_2;
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) {
    double row = 0.0;
    for (int j = 0; j < 5; ++j) row += w[j] * erf(d - c1 * x2[i] - c2 * x2[j]);
    // The umbilic term depends on a^2 + b^2 only: (i, j) and (j, i) agree.
    double umbilic = w[i] * erf(d - ch * (x2[i] + x2[i]));
    for (int j = i + 1; j < 5; ++j) umbilic += 2.0 * w[j] * erf(d - ch * (x2[i] + x2[j]));
    sum += w[i] * (row - umbilic);
  }
  return 2.0 * sum;  // the four sign quadrants of (a, b), times the 1/2 of Phi
}
}  // namespace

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
    : centre_(centre_um), rule_(&exact_rule()) {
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
  exact_ = sigma_t_ * max_curvature >= kSurfaceModeLimit;
}

double BlurredEllipsoid::value(const Vec3& p_um, double scale) const {
  const Vec3 y{p_um[0], p_um[1], p_um[2] * z_scale_};
  // kE blurred by sigma at y equals E blurred by sigma/k at c + (y - c)/k.
  const Vec3 rel = (1.0 / scale) * (y - centre_t_);
  const double sigma = sigma_t_ / scale;
  const Vec3 local{frame_t_[0][0] * rel[0] + frame_t_[1][0] * rel[1] + frame_t_[2][0] * rel[2],
                   frame_t_[0][1] * rel[0] + frame_t_[1][1] * rel[1] + frame_t_[2][1] * rel[2],
                   frame_t_[0][2] * rel[0] + frame_t_[1][2] * rel[1] + frame_t_[2][2] * rel[2]};
  return exact_ ? exact_value(local, sigma) : surface_value(local, sigma);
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
  const double ball = blurred_ball(radius - depth, radius, sigma);
  // Gaussian curvature of the ellipsoid: K = 1 / (e0 e1 e2 |g|^2)^2 (g_i = x_i / e_i^2).
  const double ee = e[0] * e[1] * e[2];
  const double gaussian_curvature = 1.0 / (ee * ee * g2 * g2);
  const double spread = std::sqrt(std::max(0.0, mean_curvature * mean_curvature - gaussian_curvature));
  if (spread * sigma < 1e-4) return ball;
  // The ball carries the mean-curvature shift exactly; the paraboloid difference adds what
  // unequal principal curvatures change at second order.
  return std::clamp(ball + anisotropy_correction(depth / sigma, sigma * (mean_curvature + spread),
                                                 sigma * (mean_curvature - spread)),
                    0.0, 1.0);
}

double BlurredEllipsoid::exact_value(const Vec3& l, double sigma) const {
  // In the principal frame the isotropic PSF is separable: the chord along the
  // shortest axis integrates in closed form (two erfs); the other two offsets are
  // integrated over the silhouette ellipse with sine substitutions that make the
  // square-root edges smooth, so Gauss-Legendre converges quickly.
  const Vec3& e = axes_t_;
  const double reach = kCutoffSigmas * sigma;
  const double inv_s = 1.0 / sigma, inv_s2 = 1.0 / (sigma * std::sqrt(2.0));
  const double norm = 1.0 / (2.0 * M_PI * sigma * sigma);
  const QuadratureRule& rule = *rule_;
  auto sine_range = [](double mid, double half, double lo, double hi, double& a0, double& a1) {
    a0 = std::asin(std::clamp((lo - mid) / half, -1.0, 1.0));
    a1 = std::asin(std::clamp((hi - mid) / half, -1.0, 1.0));
    return a0 < a1;
  };
  double ax0, ax1;
  if (!sine_range(0.0, e[0], std::max(-e[0], l[0] - reach), std::min(e[0], l[0] + reach), ax0, ax1)) {
    return 0.0;
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
    const double ax = 0.5 * (ax0 + ax1) + 0.5 * (ax1 - ax0) * rule.nodes[i];
    const double x = e[0] * std::sin(ax), cx = std::cos(ax);
    const double wx = 0.5 * (ax1 - ax0) * rule.weights[i] * e[0] * cx;
    const double y_half = e[1] * cx;
    double ay0, ay1;
    if (!(y_half > 0) ||
        !sine_range(0.0, y_half, std::max(-y_half, l[1] - reach), std::min(y_half, l[1] + reach), ay0, ay1)) {
      continue;
    }
    const double dx = (x - l[0]) * inv_s;
    const double gx = std::exp(-0.5 * dx * dx);
    double inner = 0.0;
    for (std::size_t j = 0; j < rule.nodes.size(); ++j) {
      const double ay = 0.5 * (ay0 + ay1) + 0.5 * (ay1 - ay0) * rule.nodes[j];
      const double y = y_half * std::sin(ay), cy = std::cos(ay);
      const double wy = 0.5 * (ay1 - ay0) * rule.weights[j] * y_half * cy;
      const double dy = (y - l[1]) * inv_s;
      const double h = e[2] * cx * cy;  // half-chord along the shortest axis
      const double chord = 0.5 * (std::erf((h - l[2]) * inv_s2) + std::erf((h + l[2]) * inv_s2));
      inner += wy * std::exp(-0.5 * dy * dy) * chord;
    }
    sum += wx * gx * inner;
  }
  return std::clamp(sum * norm, 0.0, 1.0);
}

}  // namespace pinhole::sim
