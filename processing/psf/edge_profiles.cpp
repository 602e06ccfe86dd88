#include "psf/edge_profiles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <tuple>

namespace pinhole::processing::psf {

namespace {

// The window, in widths of the raw profile as the smoothed one tells it
// (its width less the smoothing's), each side; towards another crossing it
// ends half-way, and must then still reach kLeastWidths.
constexpr double kWindowWidths = 6.0, kLeastWidths = 3.0;
constexpr double kClusterUm = 1.0;

// Index (x, y, z) of sample i of the line along `axis` through (b, c) of the other two.
std::array<int, 3> voxel(int axis, int i, int b, int c) {
  if (axis == 0) return {i, b, c};
  if (axis == 1) return {b, i, c};
  return {b, c, i};
}

double smoothed_at(const SmoothedStack& s, const std::array<int, 3>& v) {
  return s.at(v[0], v[1], v[2]);
}

// Keeps every other profile (and its samples): the stride doubles.
void halve(Profiles& p) {
  Profiles kept;
  for (std::size_t e = 0; e < p.edges.size(); e += 2) {
    EdgeProfile edge = p.edges[e];
    const std::size_t first = kept.offset_um.size();
    for (std::size_t k = edge.first; k < edge.first + edge.count; ++k) {
      kept.offset_um.push_back(p.offset_um[k]);
      kept.value.push_back(p.value[k]);
    }
    edge.first = first;
    kept.edges.push_back(edge);
  }
  p.edges.swap(kept.edges);
  p.offset_um.swap(kept.offset_um);
  p.value.swap(kept.value);
}

class Collector {
 public:
  Collector(const RawStack& raw, const SmoothedStack& s, const ProfileSettings& settings)
      : raw_(raw), s_(s), set_(settings) {
    const double mean_dz =
        raw.depth() > 1 ? (raw.z_um().back() - raw.z_um().front()) / (raw.depth() - 1) : 1.0;
    spacing_ = {raw.pixel(0), raw.pixel(1), mean_dz};
    turn_tolerance_ =
        0.02 * settings.contrast + 3 * std::sqrt(settings.noise_variance * s.noise_gain());
  }

  void line(int axis, int b, int c) {
    const int n = raw_.extent(axis);
    values_.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) values_[std::size_t(i)] = smoothed_at(s_, voxel(axis, i, b, c));
    crossings_.clear();
    for (int i = 0; i + 1 < n; ++i) {
      const double u = values_[std::size_t(i)] - set_.level,
                   v = values_[std::size_t(i + 1)] - set_.level;
      if ((u >= 0) == (v >= 0)) continue;
      const double p0 = raw_.position(axis, i), p1 = raw_.position(axis, i + 1);
      crossings_.push_back({i, p0 + u / (u - v) * (p1 - p0)});
    }
    for (std::size_t m = 0; m < crossings_.size(); ++m) {
      const double before =
          m > 0 ? crossings_[m - 1].second : -std::numeric_limits<double>::infinity();
      const double after = m + 1 < crossings_.size() ? crossings_[m + 1].second
                                                     : std::numeric_limits<double>::infinity();
      consider(axis, b, c, crossings_[m].first, crossings_[m].second, before, after);
    }
  }

  Profiles take() {
    for (const EdgeProfile& e : out_.edges) (e.axis == 2 ? out_.axial : out_.lateral) += 1;
    out_.clipped = std::size_t(std::count(out_.value.begin(), out_.value.end(), raw_.top()));
    out_.clusters = int(clusters_.size());
    return std::move(out_);
  }

 private:
  // A quick look at the grid's differences before the exact local field: is
  // the normal anywhere near the line?
  bool roughly_along(int axis, int b, int c, int i) const {
    const int other[2] = {axis == 0 ? 1 : 0, axis == 2 ? 1 : 2};
    const int idx[2] = {b, c};
    double g[3] = {};
    g[axis] = (values_[std::size_t(i + 1)] - values_[std::size_t(i)]) /
              (raw_.position(axis, i + 1) - raw_.position(axis, i));
    for (int o = 0; o < 2; ++o) {
      const int ax = other[o];
      if (idx[o] < 1 || idx[o] + 1 >= raw_.extent(ax)) return false;
      std::array<int, 3> lo = voxel(axis, i, b, c), hi = lo;
      lo[std::size_t(ax)] -= 1;
      hi[std::size_t(ax)] += 1;
      g[ax] = (smoothed_at(s_, hi) - smoothed_at(s_, lo)) /
              (raw_.position(ax, hi[std::size_t(ax)]) - raw_.position(ax, lo[std::size_t(ax)]));
    }
    const double norm = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    return norm > 0 && std::abs(g[axis]) / norm >= set_.min_normal_cosine - 0.1;
  }

  // The crossing of the level by s without the line's own samples (their
  // noise would otherwise move the crossing with them, and the profile would
  // read steep), between nodes i and i + 1 or next to them; NaN if none.
  double crossing_without_line(int axis, int b, int c, int i, double rho) const {
    const int n = raw_.extent(axis);
    const int lo = std::max(0, i - 1), hi = std::min(n - 1, i + 2);
    std::vector<double> excl;
    for (int j = lo; j <= hi; ++j) {
      const double own = s_.line_smoothed(axis, voxel(axis, j, b, c));
      excl.push_back((values_[std::size_t(j)] - rho * own) / (1 - rho) - set_.level);
    }
    // The bracketing pair nearest to (i, i + 1): the middle one first.
    const int order[3] = {i, i - 1, i + 1};
    for (int j : order) {
      if (j < lo || j + 1 > hi) continue;
      const double u = excl[std::size_t(j - lo)], v = excl[std::size_t(j + 1 - lo)];
      if ((u >= 0) == (v >= 0)) continue;
      const double p0 = raw_.position(axis, j), p1 = raw_.position(axis, j + 1);
      return p0 + u / (u - v) * (p1 - p0);
    }
    return std::numeric_limits<double>::quiet_NaN();
  }

  // How far from the crossing t (between nodes i and i + 1) along direction
  // dir the smoothed line keeps going the way it leaves the crossing: to the
  // last node before it turns back by more than the tolerance.
  double monotone_reach(int axis, int i, double t, int dir) const {
    const int n = raw_.extent(axis);
    int k = dir > 0 ? i + 1 : i;
    const double sign = (values_[std::size_t(k)] - set_.level) >= 0 ? 1.0 : -1.0;  // inside: rising
    double extreme = sign * values_[std::size_t(k)];
    double reach = std::abs(raw_.position(axis, k) - t);
    for (k += dir; k >= 0 && k < n; k += dir) {
      const double v = sign * values_[std::size_t(k)];
      if (v < extreme - turn_tolerance_) break;
      extreme = std::max(extreme, v);
      reach = std::abs(raw_.position(axis, k) - t);
    }
    return reach;
  }

  void consider(int axis, int b, int c, int i, double, double before, double after) {
    if (!roughly_along(axis, b, c, i)) return;
    const std::array<int, 3> at = voxel(axis, i, b, c);
    const int other[2] = {axis == 0 ? 1 : 0, axis == 2 ? 1 : 2};
    const double wb = s_.self_weight(other[0], at[std::size_t(other[0])]);
    const double wc = s_.self_weight(other[1], at[std::size_t(other[1])]);
    const double rho = wb * wc;
    const double t = crossing_without_line(axis, b, c, i, rho);
    if (std::isnan(t)) return;
    Vec3 p{};
    for (int k = 0; k < 3; ++k) p[std::size_t(k)] = raw_.position(k, at[std::size_t(k)]);
    p[std::size_t(axis)] = t;
    if (!s_.reaches(p)) return;
    const SmoothedStack::Local local = s_.local_without_line(p, axis, at);
    const double g =
        std::sqrt(local.gradient[0] * local.gradient[0] + local.gradient[1] * local.gradient[1] +
                  local.gradient[2] * local.gradient[2]);
    if (!(g > 0)) return;
    Vec3 n{};
    for (int k = 0; k < 3; ++k) n[std::size_t(k)] = -local.gradient[std::size_t(k)] / g;
    const double na = std::abs(n[std::size_t(axis)]);
    if (na < set_.min_normal_cosine) return;
    // The window: the raw profile's width, from the smoothed one's less the
    // smoothing (at least half a sample spacing).
    const double width = set_.contrast / (std::sqrt(2 * std::numbers::pi) * g);
    double smoothing = 0;
    for (int k = 0; k < 3; ++k)
      smoothing += n[std::size_t(k)] * n[std::size_t(k)] * s_.kernel_variance_um2()[std::size_t(k)];
    const double spacing = spacing_[std::size_t(axis)];
    const double raw_width =
        std::sqrt(std::max(width * width - smoothing, 0.25 * spacing * spacing));
    const double full = std::max(kWindowWidths * raw_width / na, 2 * spacing);
    const double least = std::max(kLeastWidths * raw_width / na, 1.5 * spacing);
    double left = std::min(full, 0.5 * (t - before)), right = std::min(full, 0.5 * (after - t));
    // Each side ends where the smoothed data turn back (another boundary
    // near the line that it does not cross), by more than the noise allows.
    left = std::min(left, monotone_reach(axis, i, t, -1));
    right = std::min(right, monotone_reach(axis, i, t, +1));
    if (left < least || right < least) return;
    const int n_axis = raw_.extent(axis);
    if (t - left < raw_.position(axis, 0) || t + right > raw_.position(axis, n_axis - 1)) return;
    // Accepted: thinned to max_profiles in grid order.
    if (accepted_++ % stride_ != 0) return;
    EdgeProfile e;
    e.axis = axis;
    e.crossing_um = p;
    e.normal = n;
    e.gradient = g;
    // var(s without the line) / |grad s|^2: the separable kernel's squared
    // weights, less the line's own.
    const double ga = s_.weight_gain(axis, at[std::size_t(axis)]);
    const double gain = (ga * s_.weight_gain(other[0], at[std::size_t(other[0])]) *
                             s_.weight_gain(other[1], at[std::size_t(other[1])]) -
                         ga * rho * rho) /
                        ((1 - rho) * (1 - rho));
    e.locate_variance_um2 = set_.noise_variance * gain / (g * g);
    e.own_share = rho;
    // K = -P H P / |grad s|, P = I - n n^T.
    Mat3 ph{};
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t q = 0; q < 3; ++q) {
        double acc = 0;
        for (std::size_t l = 0; l < 3; ++l)
          acc += ((r == l ? 1.0 : 0.0) - n[r] * n[l]) * local.hessian[l][q];
        ph[r][q] = acc;
      }
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t q = 0; q < 3; ++q) {
        double acc = 0;
        for (std::size_t l = 0; l < 3; ++l) acc += ph[r][l] * ((l == q ? 1.0 : 0.0) - n[l] * n[q]);
        e.shape[r][q] = -acc / g;
      }
    e.first = out_.offset_um.size();
    for (int k = 0; k < n_axis; ++k) {
      const double x = raw_.position(axis, k) - t;
      if (x < -left || x > right) continue;
      const std::array<int, 3> v = voxel(axis, k, b, c);
      const double value = raw_.at(v[0], v[1], v[2]);
      out_.offset_um.push_back(x);
      out_.value.push_back(value);
    }
    e.count = out_.offset_um.size() - e.first;
    const auto key =
        std::make_tuple(int(std::floor(p[0] / kClusterUm)), int(std::floor(p[1] / kClusterUm)),
                        int(std::floor(p[2] / kClusterUm)));
    e.cluster = clusters_.emplace(key, int(clusters_.size())).first->second;
    out_.edges.push_back(e);
    if (int(out_.edges.size()) > set_.max_profiles) {
      halve(out_);
      stride_ *= 2;
    }
  }

  const RawStack& raw_;
  const SmoothedStack& s_;
  ProfileSettings set_;
  Vec3 spacing_{};
  double turn_tolerance_ = 0;
  std::vector<double> values_;
  std::vector<std::pair<int, double>> crossings_;  // (lower sample, position)
  std::map<std::tuple<int, int, int>, int> clusters_;
  long long accepted_ = 0, stride_ = 1;
  Profiles out_;
};

}  // namespace

Profiles collect_profiles(const RawStack& raw, const SmoothedStack& smoothed,
                          const ProfileSettings& settings) {
  Collector collect(raw, smoothed, settings);
  for (int axis = 0; axis < 3; ++axis) {
    const int nb = raw.extent(axis == 0 ? 1 : 0), nc = raw.extent(axis == 2 ? 1 : 2);
    for (int c = 0; c < nc; ++c)
      for (int b = 0; b < nb; ++b) collect.line(axis, b, c);
  }
  return collect.take();
}

}  // namespace pinhole::processing::psf
