#include "threshold/censored_step_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace pinhole::processing::threshold {

namespace {

double phi(double z) {
  return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi);
}
double cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

constexpr int kMaxGroups = 4;
// Gauss-Hermite nodes and weights for a unit normal (5 points).
constexpr int kNodes = 5;
constexpr double kNode[kNodes] = {-2.856970013872806, -1.355626179974266, 0.0, 1.355626179974266,
                                  2.856970013872806};
constexpr double kWeight[kNodes] = {0.011257411327720, 0.222075922005613, 0.533333333333333,
                                    0.222075922005613, 0.011257411327720};
using Params = std::array<double, kMaxGroups + 1>;  // C, k_0 ..

// Weighted least squares: each sample by the inverse of its variance at
// `weights_at` (held through a run of iterations, so the objective does not
// move with the parameters), shot noise's low tail counting most.
struct Model {
  const std::vector<CensoredProfile>& profiles;
  const CensoredFitSettings& s;
  bool quadrature = true;  // average over the origin's scatter
  Params weights_at{};
  int n() const { return 1 + s.groups; }
  double variance(double mean) const {
    return std::max(1e-6, s.background_variance + s.gain * std::max(0.0, mean - s.background));
  }
  // Sum of squares at th; with a, g: the Gauss-Newton normal equations.
  double sse(const Params& th,
             std::array<std::array<double, kMaxGroups + 1>, kMaxGroups + 1>* a = nullptr,
             Params* g = nullptr) const {
    double sum = 0;
    for (const CensoredProfile& p : profiles) {
      const std::size_t grp = std::size_t(p.group) + 1;
      const double edge = th[grp] * p.position_scale_um;
      const double spread = std::sqrt(std::max(0.0, p.scatter_variance_um2));
      const int nodes = spread > 0 && quadrature ? kNodes : 1;
      const double edge_w = weights_at[grp] * p.position_scale_um;
      for (std::size_t k = 0; k < p.value.size(); ++k) {
        const double mean_w =
            s.background + weights_at[0] * cdf((edge_w - p.distance_um[k]) / p.sigma_um);
        const double wk = 1 / variance(std::min(mean_w, s.top));
        double predicted = 0, jc = 0, jk = 0;
        for (int q = 0; q < nodes; ++q) {
          const double at = nodes == 1 ? 0.0 : spread * kNode[q],
                       weight = nodes == 1 ? 1.0 : kWeight[q];
          const double z = (edge + at - p.distance_um[k]) / p.sigma_um;
          const double mean = s.background + th[0] * cdf(z);
          double slope = 1;
          predicted += weight * censored_mean(mean, variance(mean), s.top, &slope);
          jc += weight * slope * cdf(z);
          jk += weight * slope * th[0] * phi(z) / p.sigma_um * p.position_scale_um;
        }
        const double r = p.value[k] - predicted;
        sum += wk * r * r;
        if (!a) continue;
        (*a)[0][0] += wk * jc * jc;
        (*a)[0][grp] += wk * jc * jk;
        (*a)[grp][0] += wk * jc * jk;
        (*a)[grp][grp] += wk * jk * jk;
        (*g)[0] += wk * jc * r;
        (*g)[grp] += wk * jk * r;
      }
    }
    return sum;
  }

  // The variance per grey level above B that the residuals show at th: the
  // samples whose mean lies between 5 % of the clipped range above B and 3
  // sds below the clip, each residual's square less the background's
  // variance and what the origin's scatter adds, against mean - B (through 0).
  double residual_gain(const Params& th) const {
    double sxy = 0, sxx = 0;
    const double lo = s.background + 0.05 * (s.top - s.background);
    for (const CensoredProfile& p : profiles) {
      const double edge = th[std::size_t(p.group) + 1] * p.position_scale_um;
      const double spread = std::sqrt(std::max(0.0, p.scatter_variance_um2));
      for (std::size_t k = 0; k < p.value.size(); ++k) {
        const double z = (edge - p.distance_um[k]) / p.sigma_um;
        const double mean = s.background + th[0] * cdf(z);
        if (mean < lo || mean + 3 * std::sqrt(variance(mean)) > s.top) continue;
        double predicted = 0;
        for (int q = 0; q < kNodes; ++q) {
          const double zq = (edge + spread * kNode[q] - p.distance_um[k]) / p.sigma_um;
          predicted += kWeight[q] * (s.background + th[0] * cdf(zq));
        }
        const double slope = th[0] * phi(z) / p.sigma_um, r = p.value[k] - predicted;
        const double x = mean - s.background;
        sxy += x * (r * r - s.background_variance - slope * slope * p.scatter_variance_um2);
        sxx += x * x;
      }
    }
    return sxx > 0 ? std::max(0.0, sxy / sxx) : s.gain;
  }
};

// Gaussian elimination with partial pivoting on the n x n system.
bool solve(std::array<std::array<double, kMaxGroups + 1>, kMaxGroups + 1> a, Params b, int n,
           Params& x) {
  for (int c = 0; c < n; ++c) {
    int piv = c;
    for (int r = c + 1; r < n; ++r) {
      if (std::abs(a[std::size_t(r)][std::size_t(c)]) >
          std::abs(a[std::size_t(piv)][std::size_t(c)]))
        piv = r;
    }
    if (!(std::abs(a[std::size_t(piv)][std::size_t(c)]) > 0)) return false;
    std::swap(a[std::size_t(c)], a[std::size_t(piv)]);
    std::swap(b[std::size_t(c)], b[std::size_t(piv)]);
    for (int r = c + 1; r < n; ++r) {
      const double f = a[std::size_t(r)][std::size_t(c)] / a[std::size_t(c)][std::size_t(c)];
      for (int k = c; k < n; ++k)
        a[std::size_t(r)][std::size_t(k)] -= f * a[std::size_t(c)][std::size_t(k)];
      b[std::size_t(r)] -= f * b[std::size_t(c)];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    double v = b[std::size_t(r)];
    for (int k = r + 1; k < n; ++k) v -= a[std::size_t(r)][std::size_t(k)] * x[std::size_t(k)];
    x[std::size_t(r)] = v / a[std::size_t(r)][std::size_t(r)];
  }
  return true;
}

}  // namespace

double censored_mean(double mean, double variance, double top, double* slope) {
  const double sd = std::sqrt(std::max(variance, 1e-12)), u = (mean - top) / sd;
  if (slope) *slope = 1;
  if (u < -8) return mean;
  const double above = cdf(u);  // P(X > top)
  if (slope) *slope = 1 - above;
  return mean - ((mean - top) * above + sd * phi(u));
}

CensoredFit fit_censored_steps(const std::vector<CensoredProfile>& profiles,
                               const CensoredFitSettings& settings) {
  CensoredFit fit;
  if (settings.groups < 1 || settings.groups > kMaxGroups) {
    fit.failure = "1 to " + std::to_string(kMaxGroups) + " groups of profiles";
    return fit;
  }
  std::vector<CensoredProfile> used;
  std::vector<int> in_group(std::size_t(settings.groups), 0);
  for (const CensoredProfile& p : profiles) {
    if (!(p.sigma_um > 0) || p.value.size() != p.distance_um.size() || p.group < 0 ||
        p.group >= settings.groups) {
      continue;
    }
    used.push_back(p);
    ++in_group[std::size_t(p.group)];
    fit.samples += p.value.size();
    for (double v : p.value) fit.clipped += v >= settings.top - 0.5 ? 1 : 0;
  }
  fit.profiles = used.size();
  if (fit.profiles < 20) {
    fit.failure = "too few rim profiles (" + std::to_string(fit.profiles) + ")";
    return fit;
  }
  CensoredFitSettings work = settings;
  Model model{used, work};
  const int n = model.n();
  // The start from about 1000 of the profiles.
  std::vector<CensoredProfile> some;
  const std::size_t every = std::max<std::size_t>(1, used.size() / 1000);
  for (std::size_t i = 0; i < used.size(); i += every) some.push_back(used[i]);
  Model coarse{some, work};
  coarse.quadrature = false;
  // Start: C over a geometric ladder from the clipped range to 4 times it,
  // each group's k over its own ladder (C held), the least sum of squares.
  const double range = settings.top - settings.background;
  Params th{};
  double best = std::numeric_limits<double>::infinity();
  for (double c = range; c <= 4 * range; c *= 1.1) {
    Params trial{};
    trial[0] = c;
    for (int grp = 0; grp < settings.groups; ++grp) {
      double least = std::numeric_limits<double>::infinity(), chosen = 0;
      for (double k = -3; k <= 3.001; k += 0.25) {
        Params t = trial;
        t[std::size_t(grp) + 1] = k;
        coarse.weights_at = t;
        const double e = coarse.sse(t);
        if (e < least) least = e, chosen = k;
      }
      trial[std::size_t(grp) + 1] = chosen;
    }
    coarse.weights_at = trial;
    const double e = coarse.sse(trial);
    if (e < best) best = e, th = trial;
  }
  // Levenberg-Marquardt, the weights renewed after each run.
  const int runs = settings.estimate_gain ? 4 : 2;
  for (int run = 0; run < runs; ++run) {
    if (settings.estimate_gain && run > 0) work.gain = model.residual_gain(th);
    model.weights_at = th;
    double lambda = 1e-3;
    for (int it = 0; it < settings.iterations && lambda < 1e12; ++it) {
      std::array<std::array<double, kMaxGroups + 1>, kMaxGroups + 1> a{};
      Params g{};
      const double current = model.sse(th, &a, &g);
      bool improved = false;
      while (lambda < 1e12) {
        auto damped = a;
        for (int i = 0; i < n; ++i) damped[std::size_t(i)][std::size_t(i)] *= 1 + lambda;
        Params step{};
        if (solve(damped, g, n, step)) {
          Params next = th;
          for (int i = 0; i < n; ++i) next[std::size_t(i)] += step[std::size_t(i)];
          const double e = next[0] > 0 ? model.sse(next) : std::numeric_limits<double>::infinity();
          if (e < current) {
            th = next;
            lambda = std::max(lambda / 3, 1e-12);
            improved = std::abs(step[0]) > 1e-6 * th[0];
            for (int i = 1; i < n; ++i)
              improved = improved || std::abs(step[std::size_t(i)]) > 1e-6;
            break;
          }
        }
        lambda *= 5;
      }
      if (!improved) break;
    }
  }
  if (!(th[0] > 0) || !std::isfinite(th[0])) {
    fit.failure = "the contrast did not converge";
    return fit;
  }
  fit.contrast = th[0];
  fit.gain = work.gain;
  fit.k.assign(th.begin() + 1, th.begin() + 1 + settings.groups);
  model.weights_at = th;
  fit.rms = std::sqrt(model.sse(th) / double(std::max<std::size_t>(1, fit.samples)));  // in sds
  fit.ok = true;
  return fit;
}

}  // namespace pinhole::processing::threshold
