#include "psf/edge_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "psf/curved_edge.hpp"

namespace pinhole::processing::psf {

namespace {

constexpr int kParams = 7;  // sx, sz, B, C, d0, excess kurtosis lateral, axial
// The Edgeworth profile's density phi (1 + excess / 24 He4) stays positive
// to 3 sigma in this range (a box is -1.2, a Gaussian 0).
constexpr double kMinExcess = -1.2, kMaxExcess = 4.0;
constexpr double kExcessPrior = 0.5;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int kAnalytic = kParams - 2;  // B, C, d0 and the kurtoses have analytic derivatives
using Theta = std::array<double, kParams>;
using Square = std::array<std::array<double, kParams>, kParams>;

enum class Class { All, Lateral, Axial };

// Solves a x = b (kParams unknowns) by Gaussian elimination with partial
// pivoting; false when singular.
bool solve(Square a, Theta b, Theta& x) {
  for (int c = 0; c < kParams; ++c) {
    int pivot = c;
    for (int r = c + 1; r < kParams; ++r)
      if (std::abs(a[std::size_t(r)][std::size_t(c)]) >
          std::abs(a[std::size_t(pivot)][std::size_t(c)]))
        pivot = r;
    if (!(std::abs(a[std::size_t(pivot)][std::size_t(c)]) > 1e-300)) return false;
    std::swap(a[std::size_t(c)], a[std::size_t(pivot)]);
    std::swap(b[std::size_t(c)], b[std::size_t(pivot)]);
    for (int r = c + 1; r < kParams; ++r) {
      const double f = a[std::size_t(r)][std::size_t(c)] / a[std::size_t(c)][std::size_t(c)];
      for (int k = c; k < kParams; ++k)
        a[std::size_t(r)][std::size_t(k)] -= f * a[std::size_t(c)][std::size_t(k)];
      b[std::size_t(r)] -= f * b[std::size_t(c)];
    }
  }
  for (int r = kParams - 1; r >= 0; --r) {
    double s = b[std::size_t(r)];
    for (int k = r + 1; k < kParams; ++k)
      s -= a[std::size_t(r)][std::size_t(k)] * x[std::size_t(k)];
    x[std::size_t(r)] = s / a[std::size_t(r)][std::size_t(r)];
  }
  return std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
}

bool invert(const Square& a, Square& inverse) {
  for (int c = 0; c < kParams; ++c) {
    Theta e{}, col{};
    e[std::size_t(c)] = 1;
    if (!solve(a, e, col)) return false;
    for (int r = 0; r < kParams; ++r) inverse[std::size_t(r)][std::size_t(c)] = col[std::size_t(r)];
  }
  return true;
}

class Model {
 public:
  Model(const Profiles& p, const FitSettings& s) : p_(p), s_(s) {
    variance_slope_ =
        s.contrast > 0 ? (s.plateau_variance - s.background_variance) / s.contrast : 0.0;
    for (std::size_t e = 0; e < p.edges.size(); ++e) {
      const EdgeProfile& edge = p.edges[e];
      Edge m;
      m.index = e;
      m.first = offset_.size();
      for (std::size_t k = edge.first; k < edge.first + edge.count; ++k) {
        offset_.push_back(p.offset_um[k]);
        value_.push_back(p.value[k]);
        cluster_.push_back(edge.cluster);
      }
      m.count = offset_.size() - m.first;
      m.normal_along = edge.normal[std::size_t(edge.axis)];
      m.curvature_along = line_curvature(edge.normal, edge.shape, edge.axis);
      if (m.count > 0) edges_.push_back(m);
    }
  }

  std::size_t size() const { return value_.size(); }

  // Fixes each line's choice of quadrature at the blur of th, so that the
  // model is smooth in the blur from here on.
  void fix_quadrature(const Theta& th) {
    const Vec3 blur{th[0] * th[0], th[0] * th[0], th[1] * th[1]};
    for (Edge& m : edges_) {
      const EdgeProfile& edge = p_.edges[m.index];
      m.quadrature_raw = curved_edge(edge.normal, edge.shape, blur, edge.axis).quadrature ? 1 : 0;
      m.quadrature_smoothed =
          curved_edge(edge.normal, edge.shape, smoothed_blur(blur, edge), edge.axis).quadrature ? 1
                                                                                                : 0;
    }
  }
  const std::vector<double>& values() const { return value_; }
  const std::vector<int>& clusters() const { return cluster_; }

  // The model's value of every sample of the class (the others' entries are
  // left as they are). The centre's level term uses (level_b, level_c);
  // phi_only: the profile alone, as if B = 0 and C = 1, unclipped. With
  // partials, also d value / d theta_j for j = 2 .. 6 (B, C, d0, the two
  // kurtoses), kParams - 2 a sample.
  void evaluate(const Theta& th, double level_b, double level_c, bool phi_only, Class which,
                std::vector<double>& out, std::vector<double>* partials = nullptr,
                std::size_t every = 1) const {
    out.resize(value_.size());
    if (partials) partials->resize(value_.size() * kAnalytic);
    const Vec3 blur{th[0] * th[0], th[0] * th[0], th[1] * th[1]};
    const double b = phi_only ? 0.0 : th[2], c = phi_only ? 1.0 : th[3];
    for (const Edge& m : edges_) {
      const EdgeProfile& edge = p_.edges[m.index];
      if (!wanted(edge, which) || m.index % every != 0) continue;
      const Vec3 smoothed = smoothed_blur(blur, edge);
      const CurvedEdge raw =
          curved_edge(edge.normal, edge.shape, blur, edge.axis, m.quadrature_raw);
      const CurvedEdge sm =
          curved_edge(edge.normal, edge.shape, smoothed, edge.axis, m.quadrature_smoothed);
      // Where the surface lies along the normal from the crossing: the
      // smoothed data's half-maximum, then the smoothing's shift outward.
      const double surface =
          (s_.level - level_b - 0.5 * level_c) / edge.gradient + sm.shift() + th[4];
      const bool axial = edge.axis == 2;
      const double excess = axial ? th[6] : th[5];
      for (std::size_t k = m.first; k < m.first + m.count; ++k) {
        const double t = offset_[k];
        const double d = m.normal_along * t + 0.5 * t * t * m.curvature_along;
        const double extra =
            2 * t * raw.line_cross + t * t * raw.line_square + edge.locate_variance_um2;
        const ProfilePoint f = raw.at_depth(surface - d, extra, excess);
        double slope = 1;  // d clipped / d mean
        out[k] = b + c * f.f;
        if (!phi_only && s_.top > 0) out[k] = clipped_mean(out[k], slope);
        if (!partials) continue;
        // d surface / dB = -1 / g, d surface / dC = -1 / (2 g), d surface / d d0 = 1.
        double* p = &(*partials)[k * kAnalytic];
        p[0] = slope * (1 - c * f.df_dc / edge.gradient);          // B
        p[1] = slope * (f.f - 0.5 * c * f.df_dc / edge.gradient);  // C
        p[2] = slope * c * f.df_dc;                                // d0
        p[3] = axial ? 0.0 : slope * c * f.df_dexcess;             // lateral kurtosis
        p[4] = axial ? slope * c * f.df_dexcess : 0.0;             // axial kurtosis
      }
    }
  }

  // E[min(X, top)] for X ~ N(mean, var(mean)), and its derivative in the
  // mean (the variance's dependence left out: P(X < top)).
  double clipped_mean(double mean, double& slope) const {
    const double var =
        std::max(1e-6, s_.background_variance + (mean - s_.background) * variance_slope_);
    const double sd = std::sqrt(var), u = (mean - s_.top) / sd;
    if (u < -8) return mean;
    const double above = 0.5 * std::erfc(-u / std::sqrt(2.0));  // P(X > top)
    slope = 1 - above;
    return mean - ((mean - s_.top) * above +
                   sd * std::exp(-0.5 * u * u) / std::sqrt(2 * std::numbers::pi));
  }

  void predict(const Theta& th, std::vector<double>& out) const {
    evaluate(th, th[2], th[3], false, Class::All, out);
  }

  double sse(const Theta& th, std::vector<double>& work) const {
    predict(th, work);
    double s = 0;
    for (std::size_t k = 0; k < value_.size(); ++k)
      s += (value_[k] - work[k]) * (value_[k] - work[k]);
    return s;
  }

  // B and C by linear least squares over the class's samples with the blur
  // fixed (the centre's level term at th's B and C), and the sum of squares.
  double best_linear(Theta& th, Class which, std::vector<double>& work, std::size_t every) const {
    evaluate(th, th[2], th[3], true, which, work, nullptr, every);
    double n = 0, sf = 0, sff = 0, sv = 0, sfv = 0;
    for (const Edge& m : edges_) {
      if (!wanted(p_.edges[m.index], which) || m.index % every != 0) continue;
      for (std::size_t k = m.first; k < m.first + m.count; ++k) {
        n += 1;
        sf += work[k];
        sff += work[k] * work[k];
        sv += value_[k];
        sfv += work[k] * value_[k];
      }
    }
    const double det = n * sff - sf * sf;
    if (!(det > 0)) return kInfinity;
    const double c = (n * sfv - sf * sv) / det, b = (sv - c * sf) / n;
    double s = 0;
    for (const Edge& m : edges_) {
      if (!wanted(p_.edges[m.index], which) || m.index % every != 0) continue;
      for (std::size_t k = m.first; k < m.first + m.count; ++k) {
        const double r = value_[k] - b - c * work[k];
        s += r * r;
      }
    }
    th[2] = b;
    th[3] = c;
    return s;
  }

 private:
  // The blur of the field a line's crossing comes from: the data's and the
  // smoothing's, the latter widened across the line by leaving it out.
  Vec3 smoothed_blur(const Vec3& blur, const EdgeProfile& edge) const {
    Vec3 out{};
    for (std::size_t i = 0; i < 3; ++i) {
      const double across = int(i) == edge.axis ? 1.0 : 1 / (1 - edge.own_share);
      out[i] = blur[i] + s_.smoothing_variance_um2[i] * across;
    }
    return out;
  }

  struct Edge {
    std::size_t index = 0, first = 0, count = 0;
    double normal_along = 0, curvature_along = 0;
    int quadrature_raw = -1, quadrature_smoothed = -1;  // -1: chosen per evaluation
  };
  static bool wanted(const EdgeProfile& e, Class c) {
    return c == Class::All || (c == Class::Axial) == (e.axis == 2);
  }

  const Profiles& p_;
  FitSettings s_;
  std::vector<Edge> edges_;
  std::vector<double> offset_, value_;
  std::vector<int> cluster_;
  double variance_slope_ = 0;
};

// The sigma of the class whose sum of squares is least over a geometric
// ladder (the other sigma in proportion), B and C linear at each rung; on
// about 2000 of the class's profiles, as it only starts the fit.
void coarse_search(const Model& model, const FitSettings& s, int which_sigma, Theta& th,
                   std::vector<double>& work, std::size_t every) {
  double best = kInfinity;
  Theta chosen = th;
  for (double sigma = std::max(s.min_sigma_um, 0.02); sigma < std::min(s.max_sigma_um, 2.0);
       sigma *= 1.2) {
    Theta trial = th;
    trial[std::size_t(which_sigma)] = sigma;
    if (which_sigma == 0) trial[1] = 2.5 * sigma;
    const double e =
        model.best_linear(trial, which_sigma == 0 ? Class::Lateral : Class::Axial, work, every);
    if (e < best) best = e, chosen = trial;
  }
  th[std::size_t(which_sigma)] = chosen[std::size_t(which_sigma)];
  if (which_sigma == 0) th[1] = chosen[1];
}

// The model and its Jacobian at th (row-major, kParams a row): forward
// differences for the two sigmas, analytic for the others.
void jacobian(const Model& model, const Theta& th, std::vector<double>& at,
              std::vector<double>& jac, std::vector<double>& work, std::vector<double>& partials) {
  const std::size_t n = model.size();
  model.evaluate(th, th[2], th[3], false, Class::All, at, &partials);
  jac.assign(n * kParams, 0.0);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j < std::size_t(kAnalytic); ++j)
      jac[k * kParams + 2 + j] = partials[k * kAnalytic + j];
  for (int j = 0; j < 2; ++j) {
    Theta moved = th;
    const double h = 1e-5 * std::max(th[std::size_t(j)], 1e-3);
    moved[std::size_t(j)] += h;
    model.predict(moved, work);
    for (std::size_t k = 0; k < n; ++k) jac[k * kParams + std::size_t(j)] = (work[k] - at[k]) / h;
  }
}

}  // namespace

EdgeFit fit_edges(const Profiles& profiles, const FitSettings& s) {
  EdgeFit fit;
  Model model(profiles, s);
  fit.samples = model.size();
  if (model.size() < std::size_t(20 * kParams)) {
    fit.failure = "too few unclipped samples (" + std::to_string(model.size()) + ")";
    return fit;
  }
  std::vector<double> work, pred, jac, partials;
  Theta th{0, 0, s.background, s.contrast, 0, 0, 0};
  const std::size_t every = std::max<std::size_t>(1, profiles.edges.size() / 1500);
  coarse_search(model, s, 0, th, work, every);
  th[2] = s.background;
  th[3] = s.contrast;
  coarse_search(model, s, 1, th, work, every);
  th[2] = s.background;
  th[3] = s.contrast;
  model.fix_quadrature(th);
  auto valid = [&](const Theta& t) {
    return t[0] > s.min_sigma_um && t[1] > s.min_sigma_um && t[0] < s.max_sigma_um &&
           t[1] < s.max_sigma_um && t[3] > 0 && t[5] >= kMinExcess && t[5] <= kMaxExcess &&
           t[6] >= kMinExcess && t[6] <= kMaxExcess &&
           std::all_of(t.begin(), t.end(), [](double v) { return std::isfinite(v); });
  };
  // The kurtosis is pulled towards 0 (a Gaussian blur) with the weight of a
  // prior of sd kExcessPrior against the data's noise: noise-free edges set
  // it, noisy ones cannot trade it against the width.
  const double prior = model.sse(th, work) / double(model.size()) / (kExcessPrior * kExcessPrior);
  auto objective = [&](const Theta& t) {
    return model.sse(t, work) + prior * (t[5] * t[5] + t[6] * t[6]);
  };
  double current = objective(th);
  double lambda = 1e-3;
  for (int iteration = 0; iteration < 200 && lambda < 1e12; ++iteration) {
    jacobian(model, th, pred, jac, work, partials);
    Square a{};
    Theta g{};
    const std::vector<double>& v = model.values();
    for (std::size_t k = 0; k < model.size(); ++k) {
      const double* row = &jac[k * kParams];
      const double r = v[k] - pred[k];
      for (std::size_t i = 0; i < kParams; ++i) {
        g[i] += row[i] * r;
        for (std::size_t j = 0; j < kParams; ++j) a[i][j] += row[i] * row[j];
      }
    }
    for (std::size_t i = 5; i < 7; ++i) {
      a[i][i] += prior;
      g[i] -= prior * th[i];
    }
    bool improved = false;
    while (lambda < 1e12) {
      Square damped = a;
      for (std::size_t i = 0; i < kParams; ++i) damped[i][i] *= 1 + lambda;
      Theta step{};
      if (solve(damped, g, step)) {
        Theta next = th;
        for (std::size_t i = 0; i < kParams; ++i) next[i] += step[i];
        const double e = valid(next) ? objective(next) : kInfinity;
        if (e < current) {
          // Converged when the blur moves by less than 1e-6 of itself.
          const bool tiny = std::abs(step[0]) < 1e-6 * th[0] && std::abs(step[1]) < 1e-6 * th[1];
          th = next;
          const double gain = current - e;
          current = e;
          lambda = std::max(lambda / 3, 1e-12);
          improved = !tiny && gain > 1e-12 * current;
          break;
        }
      }
      lambda *= 5;
    }
    if (!improved) break;
  }
  fit.sx = th[0];
  fit.sz = th[1];
  fit.background = th[2];
  fit.contrast = th[3];
  fit.offset_um = th[4];
  fit.rms = std::sqrt(model.sse(th, work) / double(model.size()));
  for (int i = 0; i < 2; ++i) {
    if (th[std::size_t(i)] < 1.05 * s.min_sigma_um || th[std::size_t(i)] > 0.95 * s.max_sigma_um) {
      fit.failure = std::string(i == 0 ? "sigma_xy" : "sigma_z") +
                    " ran to the end of its range (" + std::to_string(th[std::size_t(i)]) + " um)";
      return fit;
    }
  }
  // Cluster-robust covariance: (J^T J)^-1 (sum_g s_g s_g^T) (J^T J)^-1.
  jacobian(model, th, pred, jac, work, partials);
  Square a{}, meat{}, bread{};
  std::map<int, Theta> scores;
  const std::vector<double>& v = model.values();
  for (std::size_t k = 0; k < model.size(); ++k) {
    const double* row = &jac[k * kParams];
    const double r = v[k] - pred[k];
    Theta& sc = scores[model.clusters()[k]];
    for (std::size_t i = 0; i < kParams; ++i) {
      sc[i] += row[i] * r;
      for (std::size_t j = 0; j < kParams; ++j) a[i][j] += row[i] * row[j];
    }
  }
  for (std::size_t i = 5; i < 7; ++i) a[i][i] += prior;
  if (!invert(a, bread) || scores.size() < 2) {
    fit.failure = "the fit is ill-conditioned (its normal equations are singular)";
    return fit;
  }
  const double g = double(scores.size());
  for (const auto& [cluster, sc] : scores)
    for (std::size_t i = 0; i < kParams; ++i)
      for (std::size_t j = 0; j < kParams; ++j) meat[i][j] += sc[i] * sc[j] * g / (g - 1);
  Square cov{};
  for (std::size_t i = 0; i < kParams; ++i)
    for (std::size_t j = 0; j < kParams; ++j) {
      double acc = 0;
      for (std::size_t k = 0; k < kParams; ++k)
        for (std::size_t l = 0; l < kParams; ++l) acc += bread[i][k] * meat[k][l] * bread[l][j];
      cov[i][j] = acc;
    }
  fit.sx_se = std::sqrt(std::max(0.0, cov[0][0]));
  fit.sz_se = std::sqrt(std::max(0.0, cov[1][1]));
  fit.ok = true;
  return fit;
}

}  // namespace pinhole::processing::psf
