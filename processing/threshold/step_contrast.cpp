#include "threshold/step_contrast.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "filters/vector_clones.hpp"

namespace pinhole::processing::threshold {
namespace {

// Most edges lie far from the level (background, interior): the scans test
// blocks of kEdgeBlock edges branch-free first, a fixed count that the
// compiler vectorises, and visit the edges one at a time, in the same order
// as without the test, only in a block where some edge may meet (lo, hi)
// (a row's last few edges are always visited). The test is max(a, b) > lo
// and min(a, b) < hi written per end, true wherever that is.
constexpr int kEdgeBlock = 32;
bool block_may_meet(const float* __restrict a, const float* __restrict b, float lo, float hi) {
  int any = 0;
  for (int x = 0; x < kEdgeBlock; ++x) any |= ((a[x] > lo) | (b[x] > lo)) & ((a[x] < hi) | (b[x] < hi));
  return any != 0;
}

double Phi(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }
double phi(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi); }

}  // namespace

double mean_step(double r) {
  if (!(r > 0)) return 0;
  if (r < 1e-4) return phi(0) * r;  // 2 (phi(r) - phi(0)) / r loses its digits
  return 2 * Phi(r) - 1 + 2 * (phi(r) - phi(0)) / r;
}

double mean_step(double r, double excess) {
  if (!(r > 0)) return 0;
  const double edgeworth = r < 1e-4 ? 3 * phi(0) * r : 2 / r * (phi(r) * (r * r - 1) + phi(0));
  return mean_step(r) + excess / 24 * edgeworth;
}

double fourth_cumulant(const std::vector<double>& weights, double h_um) {
  const double c = 0.5 * (double(weights.size()) - 1);
  double m2 = 0, m4 = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    const double d = (double(i) - c) * h_um;
    m2 += weights[i] * d * d;
    m4 += weights[i] * d * d * d * d;
  }
  return m4 - 3 * m2 * m2;
}

double curvature_reduction(const std::array<double, 3>& n, const std::array<std::array<double, 3>, 3>& k,
                           const std::array<double, 3>& sigma2) {
  double sn2 = 0;
  for (int i = 0; i < 3; ++i) sn2 += n[i] * n[i] * sigma2[i];
  if (!(sn2 > 0)) return 0;
  // u = P Sigma n, M = P Sigma P, C = M - u u^T / sigma_n^2.
  double u[3], c[3][3];
  for (int i = 0; i < 3; ++i) u[i] = sigma2[i] * n[i] - n[i] * sn2;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      // (P Sigma P)_ij = Sigma_ij - n_i (Sigma n)_j - (Sigma n)_i n_j + n_i n_j sigma_n^2
      const double m = (i == j ? sigma2[i] : 0.0) - n[i] * sigma2[j] * n[j] - sigma2[i] * n[i] * n[j] +
                       n[i] * n[j] * sn2;
      c[i][j] = m - u[i] * u[j] / sn2;
    }
  }
  double kc[3][3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l) kc[i][j] += k[i][l] * c[l][j];
  double tr2 = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) tr2 += kc[i][j] * kc[j][i];
  // a^T K C K a with a = u / sigma_n^2.
  double ka[3] = {}, ckka[3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ka[i] += k[i][j] * u[j] / sn2;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ckka[i] += c[i][j] * ka[j];
  double akcka = 0;
  for (int i = 0; i < 3; ++i) akcka += ka[i] * ckka[i];
  return tr2 / (4 * sn2) - akcka;
}

StepAccumulator::StepAccumulator(StepSettings settings) : s_(settings) {
  s_.bins = std::max(1, s_.bins);
  bin_width_ = (s_.level_hi - s_.level_lo) / s_.bins;
  const std::size_t n = std::size_t(s_.bins) + 1;
  d_steps_.assign(n, 0.0);
  d_expected_.assign(n, 0.0);
  d_excess_.assign(n, 0.0);
  d_edges_.assign(n, 0.0);
}

std::size_t StepAccumulator::slices_held() const { return window_.size(); }

std::vector<float> StepAccumulator::buffer_to_refill() {
  if (window_.size() < 4) return {};
  return std::move(window_.front().v);  // (retire() reads its components only)
}

std::vector<float> StepAccumulator::add(double z_um, double smoothing_variance_z_um2, std::vector<float> values) {
  return add_slice(z_um, smoothing_variance_z_um2, std::move(values), nullptr);
}

std::vector<float> StepAccumulator::add(double z_um, double smoothing_variance_z_um2, std::vector<float> values,
                                        RowSides sides) {
  if (sides.above.size() != std::size_t(s_.height) || sides.below.size() != std::size_t(s_.height)) {
    throw std::invalid_argument("StepAccumulator: row sides for another height");
  }
  return add_slice(z_um, smoothing_variance_z_um2, std::move(values), &sides);
}

std::vector<float> StepAccumulator::add_slice(double z_um, double smoothing_variance_z_um2, std::vector<float> values,
                                              RowSides* sides) {
  if (window_.size() == 4) {
    std::rotate(window_.begin(), window_.begin() + 1, window_.end());
    retire(window_.back());  // the oldest slice: every edge of its components is in
    window_.back().v.swap(values);  // values now holds the oldest slice's buffer
    window_.back().z = z_um;
    window_.back().variance_z = smoothing_variance_z_um2;
  } else {
    window_.push_back(Slice{z_um, smoothing_variance_z_um2, std::move(values), 0, {}, {}, {}, {}});
    values = {};
  }
  window_.back().index = added_;
  if (sides) {
    window_.back().sides = std::move(*sides);
  } else {
    find_row_sides(window_.back());
  }
  if (s_.attribute_level) label_components(window_.back());
  ++added_;
  // Window slices 0..3 = k - 1 .. k + 2: the in-plane edges of k and the z
  // edges between k and k + 1 have the derivatives of both their ends.
  if (window_.size() == 4 && bin_width_ > 0 && s_.width >= 5 && s_.height >= 5) {
    edges_in_plane(1);
    edges_along_z();
  }
  return values;
}

// 4-connected components of the pixels >= attribute_level, numbered in
// raster order of their first pixel (union-find on the runs of the row
// above, roots the smallest index), each with its brightest pixel. The
// labels are kept as the runs themselves (a slice-sized label array would
// be fresh memory, and page faults, at every step pass), each with its
// component, looked up by row (label_at()).
void StepAccumulator::label_components(Slice& s) const {
  const float level = float(*s_.attribute_level);
  const std::size_t w = std::size_t(s_.width), h = std::size_t(s_.height);
  // Runs of pixels >= the level, row by row, each a provisional label
  // joined with the runs it touches in the row above (4-connected). Labels
  // are made in raster order of their run's first pixel and a root is its
  // set's smallest, so the roots in order of making are the components in
  // raster order of their first pixel.
  std::vector<LevelRun>& runs = s.level_runs;
  runs.clear();
  s.row_runs.resize(h + 1);
  std::vector<std::int32_t> parent;
  auto find = [&](std::int32_t a) {
    while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    return a;
  };
  const float* v = s.v.data();
  const bool skip_rows = skips_rows_below_level();
  std::size_t above_first = 0, above_end = 0;  // the previous row's runs
  for (std::size_t y = 0; y < h; ++y) {
    const std::size_t row_first = runs.size();
    s.row_runs[y] = std::uint32_t(row_first);
    if (skip_rows && !s.sides.above[y]) {  // nothing above level_lo, so nothing at the level
      above_first = above_end = row_first;
      continue;
    }
    const float* row = v + y * w;
    for (std::size_t x = 0; x < w;) {
      // Most pixels lie below the level: blocks of them are passed over
      // with a test the compiler vectorises.
      if (x + kEdgeBlock <= w) {
        int any = 0;
        for (int t = 0; t < kEdgeBlock; ++t) any |= row[x + std::size_t(t)] >= level;
        if (!any) {
          x += kEdgeBlock;
          continue;
        }
      }
      if (!(row[x] >= level)) {
        ++x;
        continue;
      }
      std::size_t end = x + 1;
      while (end < w && row[end] >= level) ++end;
      const auto id = std::int32_t(parent.size());
      parent.push_back(id);
      runs.push_back(LevelRun{std::uint32_t(x), std::uint32_t(end), id});
      for (std::size_t i = above_first; i < above_end; ++i) {
        const LevelRun& up = runs[i];
        if (up.x1 <= x || up.x0 >= end) continue;
        const std::int32_t ra = find(up.label), rb = find(id);
        if (ra != rb) parent[std::size_t(std::max(ra, rb))] = std::min(ra, rb);
      }
      x = end;
    }
    above_first = row_first;
    above_end = runs.size();
  }
  s.row_runs[h] = std::uint32_t(runs.size());
  std::vector<std::int32_t> final_label(parent.size(), -1);
  std::int32_t count = 0;
  for (std::size_t i = 0; i < parent.size(); ++i) {
    if (find(std::int32_t(i)) == std::int32_t(i)) final_label[i] = count++;
  }
  s.components.assign(std::size_t(count), Component{});
  std::vector<std::uint8_t> seen(std::size_t(count), 0);
  // Each run its component; each component's brightest pixel, the first in
  // raster order on a tie (the runs are in raster order).
  for (std::size_t y = 0; y < h; ++y) {
    for (std::uint32_t i = s.row_runs[y]; i < s.row_runs[y + 1]; ++i) {
      LevelRun& r = runs[i];
      r.label = final_label[std::size_t(find(r.label))];
      Component& c = s.components[std::size_t(r.label)];
      const std::size_t row = y * w;
      for (std::size_t p = row + r.x0; p < row + r.x1; ++p) {
        if (!seen[std::size_t(r.label)] || v[p] > c.brightest) {
          c.anchor = p;
          c.brightest = v[p];
          seen[std::size_t(r.label)] = 1;
        }
      }
    }
  }
}

std::int32_t StepAccumulator::label_at(const Slice& s, std::size_t p) const {
  const std::size_t y = p / std::size_t(s_.width);
  const auto x = std::uint32_t(p - y * std::size_t(s_.width));
  for (std::uint32_t i = s.row_runs[y]; i < s.row_runs[y + 1]; ++i) {
    if (s.level_runs[i].x0 <= x && x < s.level_runs[i].x1) return s.level_runs[i].label;
  }
  throw std::logic_error("StepAccumulator: an edge's brighter end lies in no component");
}

void StepAccumulator::retire(Slice& s) {
  for (const Component& c : s.components) {
    if (c.sums.edges > 0) done_.push_back(ComponentSteps{s.index, c.anchor, c.sums});
  }
  s.components.clear();
}

std::vector<ComponentSteps> StepAccumulator::components() const {
  std::vector<ComponentSteps> out = done_;
  for (const Slice& s : window_) {
    for (const Component& c : s.components) {
      if (c.sums.edges > 0) out.push_back(ComponentSteps{s.index, c.anchor, c.sums});
    }
  }
  return out;
}

void StepAccumulator::attribute(int k, std::size_t p, int k1, std::size_t p1, double step, double expected,
                                double excess) {
  Slice& a = window_[std::size_t(k)];
  Slice& b = window_[std::size_t(k1)];
  const bool first = a.v[p] >= b.v[p1];
  // The brighter end is above the level (the edge crosses it): labelled.
  const std::int32_t l = first ? label_at(a, p) : label_at(b, p1);
  StepSums& sums = (first ? a : b).components[std::size_t(l)].sums;
  sums.steps += step;
  sums.expected += expected;
  sums.excess += excess;
  sums.edges += 1;
}

StepNoise step_noise(double variance, const std::array<std::vector<double>, 3>& kernels,
                     const std::array<double, 3>& h_um) {
  // The kernel's autocorrelation along each axis, lags 0..3.
  std::array<std::array<double, 4>, 3> a{};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& w = kernels[i];
    for (std::size_t m = 0; m < 4; ++m) {
      for (std::size_t k = 0; k + m < w.size(); ++k) a[i][m] += w[k] * w[k + m];
    }
  }
  auto others = [&](std::size_t i) {
    double x = variance;
    for (std::size_t j = 0; j < 3; ++j) {
      if (j != i) x *= a[j][0];
    }
    return x;
  };
  StepNoise out;
  for (std::size_t i = 0; i < 3; ++i) {
    const double h = h_um[i], o = others(i);
    out.step_variance[i] = o * 2 * (a[i][0] - a[i][1]);
    // (s2 + s1 - s0 - s-1) / 4h with the step s1 - s0.
    out.gradient_step_covariance[i] = o * (a[i][0] - a[i][2]) / (2 * h);
    out.gradient_variance[i][i] = o * (4 * a[i][0] + 2 * a[i][1] - 4 * a[i][2] - 2 * a[i][3]) / (16 * h * h);
    for (std::size_t j = 0; j < 3; ++j) {
      if (j == i) continue;
      // A central difference along j, averaged over two neighbours along i.
      const double central = others(j) * 2 * (a[j][0] - a[j][2]) / (4 * h_um[j] * h_um[j]);
      out.gradient_variance[i][j] = 0.5 * central * (1 + a[i][1] / a[i][0]);
    }
  }
  return out;
}

std::vector<double> uniform_z_weights(double sigma_um, double dz_um) {
  if (!(sigma_um > 0) || !(dz_um > 0)) return {1.0};
  const int r = int(std::floor(3 * sigma_um / dz_um));
  std::vector<double> w(std::size_t(2 * r + 1));
  double sum = 0;
  for (int j = -r; j <= r; ++j) {
    const double d = j * dz_um;
    sum += w[std::size_t(j + r)] = std::exp(-0.5 * d * d / (sigma_um * sigma_um));
  }
  for (double& x : w) x /= sum;
  return w;
}

void StepAccumulator::derivatives(int k, std::size_t p, double g[3], double hs[3][3]) const {
  const auto& lo = window_[std::size_t(k - 1)].v;
  const auto& mid = window_[std::size_t(k)].v;
  const auto& up = window_[std::size_t(k + 1)].v;
  const double zm = window_[std::size_t(k)].z - window_[std::size_t(k - 1)].z;
  const double zp = window_[std::size_t(k + 1)].z - window_[std::size_t(k)].z;
  const std::size_t st[2] = {1, std::size_t(s_.width)};
  const double hh[2] = {s_.pixel_x_um, s_.pixel_y_um};
  const double c = mid[p];
  for (int a = 0; a < 2; ++a) {
    const double plus = mid[p + st[a]], minus = mid[p - st[a]];
    g[a] = (plus - minus) / (2 * hh[a]);
    hs[a][a] = (plus - 2 * c + minus) / (hh[a] * hh[a]);
    hs[a][2] = hs[2][a] = ((double(up[p + st[a]]) - up[p - st[a]]) - (double(lo[p + st[a]]) - lo[p - st[a]])) /
                          (2 * hh[a] * (zm + zp));
  }
  hs[0][1] = hs[1][0] = (double(mid[p + st[0] + st[1]]) - mid[p + st[0] - st[1]] - mid[p - st[0] + st[1]] +
                         mid[p - st[0] - st[1]]) /
                        (4 * hh[0] * hh[1]);
  g[2] = (double(up[p]) - lo[p]) / (zm + zp);
  hs[2][2] = 2 * ((up[p] - c) / zp - (c - lo[p]) / zm) / (zm + zp);
}

void StepAccumulator::add_sums(double lo, double hi, double step, double expected, double excess) {
  // Bin b stands for the level lo + (b + 1/2) w; the edge counts where lo < it < hi.
  const double a = (lo - s_.level_lo) / bin_width_ - 0.5, b = (hi - s_.level_lo) / bin_width_ - 0.5;
  const double first = std::floor(a) + 1, last = std::ceil(b) - 1;
  const int f = int(std::max(0.0, first));
  const int l = int(std::min(double(s_.bins - 1), last));
  if (f > l) return;
  d_steps_[std::size_t(f)] += step;
  d_steps_[std::size_t(l) + 1] -= step;
  d_expected_[std::size_t(f)] += expected;
  d_expected_[std::size_t(l) + 1] -= expected;
  d_excess_[std::size_t(f)] += excess;
  d_excess_[std::size_t(l) + 1] -= excess;
  d_edges_[std::size_t(f)] += 1;
  d_edges_[std::size_t(l) + 1] -= 1;
}

void StepAccumulator::edge(int k, std::size_t p, int axis, int k1, std::size_t p1) {
  const double s0 = window_[std::size_t(k)].v[p], s1 = window_[std::size_t(k1)].v[p1];
  const double lo = std::min(s0, s1), hi = std::max(s0, s1);
  if (!(hi > s_.level_lo && lo < s_.level_hi)) return;
  // Normal and shape operator at the edge: the mean of its ends' derivatives.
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
  if (!(gg > 0)) return;
  const double gn = std::sqrt(gg);
  // Outward (the object is the bright phase): n = -grad s / |grad s|.
  const std::array<double, 3> n{-g[0] / gn, -g[1] / gn, -g[2] / gn};
  std::array<double, 3> sigma2 = s_.blur_variance_um2;
  sigma2[2] += 0.5 * (window_[std::size_t(k)].variance_z + window_[std::size_t(k1)].variance_z);
  double sn2 = 0;
  for (int a = 0; a < 3; ++a) sn2 += n[a] * n[a] * sigma2[a];
  const double length = axis == 0   ? s_.pixel_x_um
                        : axis == 1 ? s_.pixel_y_um
                                    : window_[std::size_t(k1)].z - window_[std::size_t(k)].z;
  double r = length * std::abs(n[std::size_t(axis)]) / std::sqrt(sn2);
  if (r < 0.05) return;  // an edge nearly in the surface: no step to speak of
  double scale = 1;
  if (s_.curvature != StepSettings::Curvature::None) {
    // Shape operator of the level set, convex > 0: K = -P Hs P / |grad s|.
    std::array<std::array<double, 3>, 3> kk{};
    double ph[3][3] = {};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        double x = 0;
        for (int c = 0; c < 3; ++c) x += ((a == c) - n[a] * n[c]) * hs[c][b];
        ph[a][b] = x;
      }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        double x = 0;
        for (int c = 0; c < 3; ++c) x += ph[a][c] * ((c == b) - n[c] * n[b]);
        kk[std::size_t(a)][std::size_t(b)] = -x / gn;
      }
    if (s_.curvature == StepSettings::Curvature::Ball) {
      const double h = 0.5 * (kk[0][0] + kk[1][1] + kk[2][2]);
      scale = 1 - 0.5 * sn2 * h * h;
    } else {
      const double rho = std::clamp(curvature_reduction(n, kk, sigma2), -0.5, 0.5);
      if (s_.curvature == StepSettings::Curvature::Scale) {
        scale = 1 - rho;
      } else {
        // The profile is wider by the gradient's reduction: sigma_n / (1 - rho).
        r *= 1 - rho;
      }
    }
  }
  double kappa = 0;
  for (int a = 0; a < 3; ++a) kappa += n[a] * n[a] * n[a] * n[a] * s_.fourth_cumulant_um4[std::size_t(a)];
  double expected = scale * mean_step(r, kappa / (sn2 * sn2));
  if (!(expected > 0)) return;
  if (s_.normal_noise && s_.provisional_contrast > 0) {
    // g from the noisy gradient G: E g(G + e) = g(G) + 1/2 sum_j var_j d2g/dG_j^2
    // + dg/dG_i E[e_i | crossing], E[e_i | crossing] = cov(e_i, step) / (C g)
    // in the direction of G_i (the chance to cross grows with the step).
    // Planar g(r(G)), r = h |G_i| / sqrt(Q), Q = G^T Sigma G; g' and g''
    // in closed form: g' = -2 (phi(r) - phi(0)) / r^2,
    // g'' = 2 phi(r) / r + 4 (phi(r) - phi(0)) / r^3. The bias is taken out
    // relatively.
    const auto& var = s_.noise.gradient_variance[std::size_t(axis)];
    const double q = g[0] * g[0] * sigma2[0] + g[1] * g[1] * sigma2[1] + g[2] * g[2] * sigma2[2];
    const double gi = std::abs(g[axis]), sgn = g[axis] > 0 ? 1.0 : -1.0;
    const double r0 = length * gi / std::sqrt(q);
    const double g0 = mean_step(r0);
    const double pr = phi(r0) - phi(0);
    const double d1 = -2 * pr / (r0 * r0), d2 = 2 * phi(r0) / r0 + 4 * pr / (r0 * r0 * r0);
    const double q12 = 1 / std::sqrt(q), q32 = q12 / q, q52 = q32 / q;
    double bias = 0;
    for (int j = 0; j < 3; ++j) {
      const double sj = sigma2[std::size_t(j)], gj = g[j];
      const double own = j == axis ? 1.0 : 0.0;
      const double dr = length * (own * sgn * q12 - gi * sj * gj * q32);
      const double ddr =
          length * (-2 * own * sgn * sj * gj * q32 - gi * sj * q32 + 3 * gi * sj * sj * gj * gj * q52);
      bias += 0.5 * var[std::size_t(j)] * (d2 * dr * dr + d1 * ddr);
      if (j == axis) {
        const double lean = s_.noise.gradient_step_covariance[std::size_t(axis)] /
                            (s_.provisional_contrast * expected);
        bias += d1 * dr * sgn * lean;
      }
    }
    if (g0 > 0) expected *= std::clamp(1 - bias / g0, 0.5, 1.5);
  }
  const double excess = s_.noise.step_variance[std::size_t(axis)] / expected;
  add_sums(lo, hi, hi - lo, expected, excess);
  if (s_.attribute_level && lo < *s_.attribute_level && *s_.attribute_level < hi) {
    attribute(k, p, k1, p1, hi - lo, expected, excess);
  }
}

// Most edges lie far from the window of levels: the test is inlined here
// and edge() (derivatives, curvature, noise) runs only for the others.
namespace {
// Whether some value of a row lies above lo, and some below hi.
PINHOLE_VECTOR_CLONES
void sides_of_row(const float* __restrict row, std::size_t w, float lo, float hi, std::uint8_t& above,
                  std::uint8_t& below) {
  int a = 0, b = 0;
  std::size_t x = 0;
  for (; x + kEdgeBlock <= w; x += kEdgeBlock) {  // a fixed count: vectorised at -O2 too
    for (int t = 0; t < kEdgeBlock; ++t) {
      a |= row[x + std::size_t(t)] > lo;
      b |= row[x + std::size_t(t)] < hi;
    }
  }
  for (; x < w; ++x) {
    a |= row[x] > lo;
    b |= row[x] < hi;
  }
  above = std::uint8_t(a);
  below = std::uint8_t(b);
}
}  // namespace

void StepAccumulator::find_row_sides(Slice& s) const {
  s.sides.above.resize(std::size_t(s_.height));
  s.sides.below.resize(std::size_t(s_.height));
  for (int y = 0; y < s_.height; ++y) row_sides(s.v.data() + std::size_t(y) * std::size_t(s_.width), y, s.sides);
}

void StepAccumulator::row_sides(const float* row, int y, RowSides& sides) const {
  sides_of_row(row, std::size_t(s_.width), float(s_.level_lo), float(s_.level_hi), sides.above[std::size_t(y)],
               sides.below[std::size_t(y)]);
}

RowSides StepAccumulator::row_sides(const float* row_min, const float* row_max) const {
  // The same comparisons as sides_of_row(): a NaN row end compares false.
  const float lo = float(s_.level_lo), hi = float(s_.level_hi);
  RowSides sides;
  sides.above.resize(std::size_t(s_.height));
  sides.below.resize(std::size_t(s_.height));
  for (std::size_t y = 0; y < std::size_t(s_.height); ++y) {
    sides.above[y] = row_max[y] > lo;
    sides.below[y] = row_min[y] < hi;
  }
  return sides;
}

// True when no edge within row ya of a or row yb of b, or between them, can
// meet the window: no value of either row lies above level_lo, or none
// below level_hi. (An edge meets it only if one end lies above level_lo and
// one below level_hi: a NaN end meets nothing but with the other inside.)
bool StepAccumulator::rows_miss_window(const RowSides& a, int ya, const RowSides& b, int yb) {
  const std::size_t i = std::size_t(ya), j = std::size_t(yb);
  return !(a.above[i] | b.above[j]) || !(a.below[i] | b.below[j]);
}

bool StepAccumulator::skips_rows_below_level() const {
  return s_.attribute_level && float(s_.level_lo) < float(*s_.attribute_level);
}

void StepAccumulator::rows_read(int j, const std::function<const RowSides*(int)>& sides,
                                std::vector<std::uint8_t>& read) const {
  const int h = s_.height;
  read.assign(std::size_t(h), 0);
  auto mark = [&](int from, int to) {
    for (int y = std::max(0, from); y <= std::min(h - 1, to); ++y) read[std::size_t(y)] = 1;
  };
  const RowSides* own = sides(j);
  if (s_.attribute_level) {  // label_components(): every row that may hold a pixel at the level
    const bool skip = skips_rows_below_level();
    for (int y = 0; y < h; ++y) {
      if (!skip || own->above[std::size_t(y)]) read[std::size_t(y)] = 1;
    }
  }
  // The edge scans' rows (y0 as in edges_in_plane() and edges_along_z()),
  // with the rows around their ends that derivatives() reads.
  for (int k = j - 1; k <= j + 1; ++k) {  // the in-plane edges of k: slices k - 1 .. k + 1
    const RowSides* s = sides(k);
    if (!s) continue;
    for (int y0 = 1; y0 + 2 < h; ++y0) {
      if (!rows_miss_window(*s, y0, *s, y0 + 1)) mark(y0 - 1, y0 + 2);
    }
  }
  for (int k = j - 2; k <= j + 1; ++k) {  // the z edges between k and k + 1: slices k - 1 .. k + 2
    const RowSides* a = sides(k);
    const RowSides* b = sides(k + 1);
    if (!a || !b) continue;
    for (int y0 = 1; y0 + 2 < h; ++y0) {
      if (!rows_miss_window(*a, y0, *b, y0)) mark(y0 - 1, y0 + 1);
    }
  }
}

void StepAccumulator::edges_in_plane(int k) {
  const int w = s_.width, h = s_.height;
  const float* v = window_[std::size_t(k)].v.data();
  const float lo = float(s_.level_lo), hi = float(s_.level_hi);
  auto meets = [&](float a, float b) { return std::max(a, b) > lo && std::min(a, b) < hi; };
  const Slice& s = window_[std::size_t(k)];
  for (int y = 1; y + 2 < h; ++y) {
    const std::size_t row = std::size_t(y) * std::size_t(w);
    // Rows y and y + 1: the x edges of y, the y edges between them.
    if (rows_miss_window(s.sides, y, s.sides, y + 1)) continue;
    for (int x0 = 1; x0 + 2 < w; x0 += kEdgeBlock) {
      const int x1 = std::min(x0 + kEdgeBlock, w - 2);
      if (x1 - x0 == kEdgeBlock && !block_may_meet(v + row + x0, v + row + x0 + 1, lo, hi) &&
          !block_may_meet(v + row + x0, v + row + x0 + std::size_t(w), lo, hi)) {
        continue;
      }
      for (int x = x0; x < x1; ++x) {
        const std::size_t p = row + std::size_t(x);
        if (meets(v[p], v[p + 1])) edge(k, p, 0, k, p + 1);
        if (meets(v[p], v[p + std::size_t(w)])) edge(k, p, 1, k, p + std::size_t(w));
      }
    }
  }
}

void StepAccumulator::edges_along_z() {
  const int w = s_.width, h = s_.height;
  const float* a = window_[1].v.data();
  const float* b = window_[2].v.data();
  const float lo = float(s_.level_lo), hi = float(s_.level_hi);
  for (int y = 1; y + 2 < h; ++y) {
    const std::size_t row = std::size_t(y) * std::size_t(w);
    if (rows_miss_window(window_[1].sides, y, window_[2].sides, y)) continue;
    for (int x0 = 1; x0 + 2 < w; x0 += kEdgeBlock) {
      const int x1 = std::min(x0 + kEdgeBlock, w - 2);
      if (x1 - x0 == kEdgeBlock && !block_may_meet(a + row + x0, b + row + x0, lo, hi)) continue;
      for (int x = x0; x < x1; ++x) {
        const std::size_t p = row + std::size_t(x);
        if (std::max(a[p], b[p]) > lo && std::min(a[p], b[p]) < hi) edge(1, p, 2, 2, p);
      }
    }
  }
}

std::optional<StepSums> StepAccumulator::at(double level) const {
  if (!(bin_width_ > 0)) return std::nullopt;
  const double b = std::floor((level - s_.level_lo) / bin_width_);
  if (!(b >= 0 && b < s_.bins)) return std::nullopt;
  StepSums out;
  for (int i = 0; i <= int(b); ++i) {
    out.steps += d_steps_[std::size_t(i)];
    out.expected += d_expected_[std::size_t(i)];
    out.excess += d_excess_[std::size_t(i)];
    out.edges += d_edges_[std::size_t(i)];
  }
  return out;
}

std::optional<double> contrast_of(const StepSums& sums) {
  if (!(sums.expected > 0) || !(sums.edges >= 1)) return std::nullopt;
  // c sum g + sum (v_d / g) / c = sum |step|
  const double disc = sums.steps * sums.steps - 4 * sums.expected * sums.excess;
  const double c = (sums.steps + std::sqrt(std::max(0.0, disc))) / (2 * sums.expected);
  if (!std::isfinite(c) || !(c > 0)) return std::nullopt;
  return c;
}

std::optional<double> StepAccumulator::contrast(double background, double start) const {
  double c = start;
  std::optional<double> out;
  for (int iteration = 0; iteration < 16; ++iteration) {
    const auto sums = at(background + 0.5 * c);
    if (!sums) return std::nullopt;
    const auto next = contrast_of(*sums);
    if (!next) return std::nullopt;
    const bool same = out && *next == c;
    c = *next;
    out = c;
    if (same) break;
  }
  return out;
}

}  // namespace pinhole::processing::threshold
