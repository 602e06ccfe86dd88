#include "threshold/step_contrast.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace pinhole::processing::threshold {
namespace {

double Phi(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }
double phi(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi); }

// A grid edge of length h along axis i crossing the half-maximum of a planar
// Gaussian-blurred edge (normal n, sigma_n^2 = n^T Sigma n) at a uniform
// offset steps on average by C g(r), r = h |n_i| / sigma_n.
double mean_step(double r) { return 2 * Phi(r) - 1 + 2 * (phi(r) - phi(0)) / r; }

}  // namespace

std::optional<double> step_contrast(const StepContrastInput& in) {
  const auto& s = *in.slices;
  const auto& z = *in.z_um;
  const int w = in.width, h = in.height, d = int(s.size());
  if (d < 4 || w < 5 || h < 5) return std::nullopt;
  const std::size_t sx = 1, sy = std::size_t(w);
  auto at = [&](int k, std::size_t p) { return double(s[std::size_t(k)][p]); };
  double c = in.start;
  std::optional<double> out;
  for (int iteration = 0; iteration < 3; ++iteration) {
    const double t = in.background + 0.5 * c;
    double steps = 0, expected = 0, excess = 0;
    // Gradient and Hessian of the smoothed data at (k, p), central differences.
    auto derivatives = [&](int k, std::size_t p, double g[3], double hs[3][3]) {
      const double hx = in.pixel_x_um, hy = in.pixel_y_um;
      const double zm = z[k] - z[k - 1], zp = z[k + 1] - z[k];
      const std::size_t st[2] = {sx, sy};
      const double hh[2] = {hx, hy};
      for (int a = 0; a < 2; ++a) {
        g[a] = (at(k, p + st[a]) - at(k, p - st[a])) / (2 * hh[a]);
        hs[a][a] = (at(k, p + st[a]) - 2 * at(k, p) + at(k, p - st[a])) / (hh[a] * hh[a]);
        hs[a][2] = hs[2][a] = ((at(k + 1, p + st[a]) - at(k + 1, p - st[a])) -
                               (at(k - 1, p + st[a]) - at(k - 1, p - st[a]))) /
                              (2 * hh[a] * (zm + zp));
      }
      hs[0][1] = hs[1][0] = (at(k, p + sx + sy) - at(k, p + sx - sy) - at(k, p - sx + sy) +
                             at(k, p - sx - sy)) /
                            (4 * hx * hy);
      g[2] = (at(k + 1, p) - at(k - 1, p)) / (zm + zp);
      hs[2][2] = 2 * ((at(k + 1, p) - at(k, p)) / zp - (at(k, p) - at(k - 1, p)) / zm) / (zm + zp);
    };
    for (int k = 1; k + 2 < d; ++k) {
      for (int y = 1; y + 2 < h; ++y) {
        for (int x = 1; x + 2 < w; ++x) {
          const std::size_t p = std::size_t(y) * w + x;
          const double s0 = at(k, p);
          for (int i = 0; i < 3; ++i) {
            const int k1 = i == 2 ? k + 1 : k;
            const std::size_t p1 = i == 0 ? p + sx : i == 1 ? p + sy : p;
            const double s1 = at(k1, p1);
            if ((s0 - t) * (s1 - t) >= 0) continue;
            // Normal and mean curvature at the edge: the mean of its ends'.
            double g[3] = {0, 0, 0}, hs[3][3] = {};
            for (int end = 0; end < 2; ++end) {
              double ge[3], he[3][3];
              derivatives(end ? k1 : k, end ? p1 : p, ge, he);
              for (int a = 0; a < 3; ++a) {
                g[a] += 0.5 * ge[a];
                for (int b = 0; b < 3; ++b) hs[a][b] += 0.5 * he[a][b];
              }
            }
            const double gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            if (!(gg > 0)) continue;
            double sn2 = 0, tr = 0, nhn = 0;
            for (int a = 0; a < 3; ++a) {
              sn2 += g[a] * g[a] / gg * in.blur_variance_um2[a];
              tr += hs[a][a];
              for (int b = 0; b < 3; ++b) nhn += g[a] * hs[a][b] * g[b] / gg;
            }
            const double length = i == 0 ? in.pixel_x_um : i == 1 ? in.pixel_y_um : z[k + 1] - z[k];
            const double r = length * std::abs(g[i]) / std::sqrt(gg * sn2);
            if (r < 0.05) continue;  // an edge nearly in the surface: no step to speak of
            // On a curved object the gradient at the half-maximum is lower: a
            // ball of radius R under an isotropic blur sigma by sigma^2 / (2 R^2);
            // here sigma_n^2 H^2 / 2, 2H = -(tr Hs - n Hs n) / |g| (convex > 0).
            const double mean_h = -0.5 * (tr - nhn) / std::sqrt(gg);
            const double g_r = (1 - 0.5 * sn2 * mean_h * mean_h) * mean_step(r);
            if (!(g_r > 0)) continue;
            steps += std::abs(s1 - s0);
            expected += g_r;
            // Noise: on a linear profile the steps of all crossing edges sum on
            // average to ((G h)^2 + v) / (G h), v the step noise's variance.
            excess += in.step_noise_variance[std::size_t(i)] / g_r;
          }
        }
      }
    }
    if (!(expected > 0)) return out;
    // c expected + excess / c = steps
    const double disc = steps * steps - 4 * expected * excess;
    c = (steps + std::sqrt(std::max(0.0, disc))) / (2 * expected);
    out = c;
  }
  return out;
}

}  // namespace pinhole::processing::threshold
