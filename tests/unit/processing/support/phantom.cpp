#include "support/phantom.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pinhole::processing::testing {

Mat3 identity() { return {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}; }

Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  double q[4];
  double norm = 0;
  for (double& v : q) {
    v = n(rng);
    norm += v * v;
  }
  norm = std::sqrt(norm);
  for (double& v : q) v /= norm;
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
           {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
           {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
}

double Ellipsoid::normalized_radius(const std::array<double, 3>& p) const {
  const double d[3] = {p[0] - center_um[0], p[1] - center_um[1], p[2] - center_um[2]};
  double s = 0;
  for (int i = 0; i < 3; ++i) {
    // body coordinate i = (R^T d)_i
    const double b = rotation[0][i] * d[0] + rotation[1][i] * d[1] + rotation[2][i] * d[2];
    s += (b / semi_axes_um[i]) * (b / semi_axes_um[i]);
  }
  return std::sqrt(s);
}

double ellipsoid_volume(const std::array<double, 3>& ax) {
  return 4.0 / 3.0 * std::numbers::pi * ax[0] * ax[1] * ax[2];
}

double ellipsoid_area(const std::array<double, 3>& semi) {
  std::array<double, 3> s = semi;
  std::sort(s.begin(), s.end(), std::greater<>());
  const double a = s[0], b = s[1], c = s[2];
  if (a - c < 1e-12 * a) return 4 * std::numbers::pi * a * a;
  const double phi = std::acos(c / a);
  const double k2 = (a * a * (b * b - c * c)) / (b * b * (a * a - c * c));
  const double k = std::sqrt(std::clamp(k2, 0.0, 1.0));
  const double sin_phi = std::sin(phi), cos_phi = std::cos(phi);
  return 2 * std::numbers::pi * c * c +
         2 * std::numbers::pi * a * b / sin_phi *
             (std::ellint_2(k, phi) * sin_phi * sin_phi + std::ellint_1(k, phi) * cos_phi * cos_phi);
}

namespace {

// 1-D Gaussian blur along one axis of a w x h x d volume, edge-clamped kernel
// (the kernel is truncated at 4 sigma and renormalised).
// Returns the kernel's actual variance in voxel^2 (a sampled, truncated
// Gaussian is a little narrower than sigma when sigma is about a voxel).
double blur_axis(std::vector<double>& v, int w, int h, int d, int axis, double sigma_vox) {
  if (sigma_vox <= 0) return 0;
  const int r = int(std::ceil(4 * sigma_vox));
  std::vector<double> k(2 * r + 1);
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k[i + r] = std::exp(-0.5 * i * i / (sigma_vox * sigma_vox));
  for (double& x : k) x /= sum;
  double variance = 0;
  for (int i = -r; i <= r; ++i) variance += k[i + r] * i * i;
  const int n[3] = {w, h, d};
  const std::size_t stride[3] = {1, std::size_t(w), std::size_t(w) * h};
  std::vector<double> line(n[axis]);
  std::vector<double> out = v;
  for (int z = 0; z < (axis == 2 ? 1 : d); ++z) {
    for (int y = 0; y < (axis == 1 ? 1 : h); ++y) {
      for (int x = 0; x < (axis == 0 ? 1 : w); ++x) {
        const std::size_t base = x + std::size_t(y) * w + std::size_t(z) * w * h;
        for (int i = 0; i < n[axis]; ++i) line[i] = v[base + i * stride[axis]];
        for (int i = 0; i < n[axis]; ++i) {
          double acc = 0;
          for (int j = -r; j <= r; ++j) {
            const int t = i + j;
            // Outside the field the phantom is background (0 coverage).
            if (t >= 0 && t < n[axis]) acc += k[j + r] * line[t];
          }
          out[base + i * stride[axis]] = acc;
        }
      }
    }
  }
  v.swap(out);
  return variance;
}

}  // namespace

namespace {

struct EllipsoidSet final : Body {
  const std::vector<Ellipsoid>& objects;
  explicit EllipsoidSet(const std::vector<Ellipsoid>& o) : objects(o) {}
  bool inside(const std::array<double, 3>& p) const override {
    bool in = false;
    for (const Ellipsoid& e : objects) {
      if (e.normalized_radius(p) < 1) in = !e.subtract;
    }
    return in;
  }
  // |s - 1| * a_min bounds the distance to an ellipsoid's surface (s has
  // gradient <= 1 / a_min).
  double surface_distance_bound(const std::array<double, 3>& p) const override {
    double bound = 1e300;
    for (const Ellipsoid& e : objects) {
      const double a_min = std::min({e.semi_axes_um[0], e.semi_axes_um[1], e.semi_axes_um[2]});
      bound = std::min(bound, std::abs(e.normalized_radius(p) - 1) * a_min);
    }
    return bound;
  }
};

}  // namespace

Phantom render(const PhantomSpec& spec, const std::vector<Ellipsoid>& objects) {
  return render(spec, EllipsoidSet(objects));
}

Phantom render(const PhantomSpec& spec, const Body& body) {
  Phantom ph;
  ph.grid = Grid{spec.width, spec.height, spec.depth, spec.pixel_x_um, spec.pixel_y_um};
  ph.z_um = spec.z_um;
  if (ph.z_um.empty()) {
    for (int k = 0; k < spec.depth; ++k) ph.z_um.push_back(k * spec.step_z_um);
  }
  const int w = spec.width, h = spec.height, d = spec.depth;
  std::vector<double>& cov = ph.coverage;
  cov.assign(std::size_t(w) * h * d, 0.0);
  auto inside = [&](const std::array<double, 3>& p) { return body.inside(p); };
  const int ss = spec.supersampling;
  for (int k = 0; k < d; ++k) {
    // Voxel extent in z: half-way to the neighbouring slices.
    const double z = ph.z_um[k];
    const double z_lo = k > 0 ? 0.5 * (ph.z_um[k - 1] + z) : z - 0.5 * (ph.z_um[1] - z);
    const double z_hi = k + 1 < d ? 0.5 * (ph.z_um[k + 1] + z) : z + 0.5 * (z - ph.z_um[k - 1]);
    const double half_diag = 0.5 * std::sqrt(spec.pixel_x_um * spec.pixel_x_um +
                                             spec.pixel_y_um * spec.pixel_y_um +
                                             (z_hi - z_lo) * (z_hi - z_lo));
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::array<double, 3> c{x * spec.pixel_x_um, y * spec.pixel_y_um, z};
        // Far from every surface the voxel is wholly in or out.
        const bool near = body.surface_distance_bound(c) <= half_diag * 1.01;
        double f;
        if (!near) {
          f = inside(c) ? 1.0 : 0.0;
        } else {
          int count = 0;
          for (int i = 0; i < ss; ++i) {
            for (int j = 0; j < ss; ++j) {
              for (int l = 0; l < ss; ++l) {
                const std::array<double, 3> p{
                    (x - 0.5 + (i + 0.5) / ss) * spec.pixel_x_um,
                    (y - 0.5 + (j + 0.5) / ss) * spec.pixel_y_um,
                    z_lo + (l + 0.5) / ss * (z_hi - z_lo)};
                count += inside(p);
              }
            }
          }
          f = double(count) / (ss * ss * ss);
        }
        cov[x + std::size_t(y) * w + std::size_t(k) * w * h] = f;
      }
    }
  }
  const double mean_dz = d > 1 ? (ph.z_um.back() - ph.z_um.front()) / (d - 1) : spec.step_z_um;
  // Effective blur: the kernel plus the box of partial-volume sampling (h^2 / 12).
  const double vx = blur_axis(cov, w, h, d, 0, spec.psf_sigma_xy_um / spec.pixel_x_um);
  const double vy = blur_axis(cov, w, h, d, 1, spec.psf_sigma_xy_um / spec.pixel_y_um);
  const double vz = blur_axis(cov, w, h, d, 2, spec.psf_sigma_z_um / mean_dz);
  ph.blur_sigma_um = {std::sqrt((vx + 1.0 / 12) * spec.pixel_x_um * spec.pixel_x_um),
                      std::sqrt((vy + 1.0 / 12) * spec.pixel_y_um * spec.pixel_y_um),
                      std::sqrt((vz + 1.0 / 12) * mean_dz * mean_dz)};

  std::mt19937_64 rng(spec.noise_seed);
  const double top = spec.bits == 8 ? 255.0 : 65535.0;
  if (spec.bits == 8) ph.slices8.resize(d); else ph.slices16.resize(d);
  for (int k = 0; k < d; ++k) {
    if (spec.bits == 8) ph.slices8[k].resize(std::size_t(w) * h); else ph.slices16[k].resize(std::size_t(w) * h);
    for (std::size_t p = 0; p < std::size_t(w) * h; ++p) {
      double v = spec.background + (spec.plateau - spec.background) * cov[p + k * std::size_t(w) * h];
      if (spec.photons_at_plateau > 0) {
        const double gain = spec.plateau / spec.photons_at_plateau;
        std::poisson_distribution<long> poisson(std::max(v / gain, 1e-9));
        const long photons = poisson(rng);
        if (spec.excess_noise_factor > 1 && photons > 0) {
          // A sum of `photons` Gamma(k, gain / k) gains, k = 1 / (F - 1).
          const double k = 1 / (spec.excess_noise_factor - 1);
          std::gamma_distribution<double> pmt(k * double(photons), gain / k);
          v = pmt(rng);
        } else {
          v = double(photons) * gain;
        }
      }
      v = std::clamp(std::round(v), 0.0, top);
      if (spec.bits == 8) ph.slices8[k][p] = std::uint8_t(v); else ph.slices16[k][p] = std::uint16_t(v);
    }
  }
  return ph;
}

}  // namespace pinhole::processing::testing
