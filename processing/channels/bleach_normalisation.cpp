#include "pinhole/processing/bleach_normalisation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pinhole::processing {

namespace {

constexpr double kBrightFraction = 0.25;
constexpr int kBisectionSteps = 60;

// One last-pass plane z against its neighbours z - 1 and z + 1: the sums of
// their bright voxels, dark level off. Sums, not a regression: their ratio has
// no bias from the noise of the neighbours (a regression on noisy values
// leans towards 0 by the noise's share of the variance).
struct PlanePair {
  int f = 0, fl = 0, fr = 0;
  double y = 0, l = 0, r = 0;
  std::uint64_t voxels = 0;
};

// Rescaled numerator and denominator of one pair's slope at `rate`.
void pair_terms(const PlanePair& p, double rate, double& num, double& den) {
  num = std::exp(rate * p.f) * p.y;
  den = 0.5 * (std::exp(rate * p.fl) * p.l + std::exp(rate * p.fr) * p.r);
}

double pooled_log_ratio(const std::vector<PlanePair>& pairs, double rate) {
  double num = 0, den = 0;
  for (const PlanePair& p : pairs) {
    double n, d;
    pair_terms(p, rate, n, d);
    num += n, den += d;
  }
  return std::log(num / den);
}

// The planes of `pass` whose two neighbours were taken in passes for which
// `neighbour_ok` holds, with the sums of their bright voxels.
template <class NeighbourOk>
std::vector<PlanePair> plane_pairs(const ChannelStack& stack, const std::vector<int>& frame,
                                   const std::vector<int>& pass, int which,
                                   NeighbourOk neighbour_ok, double background, double bright,
                                   int& seen) {
  std::vector<PlanePair> pairs;
  const int planes = static_cast<int>(stack.planes.size());
  for (int z = 1; z + 1 < planes; ++z) {
    if (pass[z] != which || !neighbour_ok(pass[z - 1]) || !neighbour_ok(pass[z + 1])) continue;
    ++seen;
    PlanePair p{frame[z], frame[z - 1], frame[z + 1]};
    const auto& py = stack.planes[z];
    const auto& pl = stack.planes[z - 1];
    const auto& pr = stack.planes[z + 1];
    for (std::size_t i = 0; i < py.size(); ++i) {
      if (py[i] < bright || pl[i] < bright || pr[i] < bright) continue;
      if (py[i] >= stack.max_value || pl[i] >= stack.max_value || pr[i] >= stack.max_value)
        continue;
      p.y += py[i] - background, p.l += pl[i] - background, p.r += pr[i] - background;
      ++p.voxels;
    }
    if (p.voxels > 0) pairs.push_back(p);
  }
  return pairs;
}

}  // namespace

BleachEstimate estimate_bleaching(const ChannelStack& stack, const std::vector<int>& frame,
                                  const std::vector<int>& pass) {
  const int planes = static_cast<int>(stack.planes.size());
  if (static_cast<int>(frame.size()) != planes || static_cast<int>(pass.size()) != planes) {
    throw std::invalid_argument(
        "bleach normalisation: one acquisition index and pass per plane are needed");
  }
  BleachEstimate e;
  e.background = background_level(stack);
  const double bright =
      e.background + kBrightFraction * (stack_percentile(stack, 0.999) - e.background);
  const int last = planes == 0 ? 0 : *std::max_element(pass.begin(), pass.end());
  // The last pass's planes between earlier ones, and the first pass's between
  // later ones. A plane's neighbours differ from it by the specimen's
  // curvature along z as well as by the bleaching; the curvature biases both
  // sets alike while the bleaching moves them apart, so the rate is where
  // the two ratios agree.
  int late_seen = 0, early_seen = 0;
  const std::vector<PlanePair> late = plane_pairs(
      stack, frame, pass, last, [last](int p) { return p < last; }, e.background, bright,
      late_seen);
  const std::vector<PlanePair> early = plane_pairs(
      stack, frame, pass, 0, [](int p) { return p > 0; }, e.background, bright, early_seen);
  if (last == 0 || late_seen == 0 || early_seen == 0) {
    throw std::invalid_argument(
        "bleach normalisation needs a multi-pass stack: no plane lies between planes "
        "of another pass");
  }
  if (late.empty() || early.empty()) {
    throw std::invalid_argument(
        "bleach normalisation: no bright unsaturated voxels where the passes interleave");
  }
  double frames_between = 0.0;
  for (const PlanePair& p : late) frames_between += p.f - 0.5 * (p.fl + p.fr);
  e.frames_per_pass =
      static_cast<int>(std::lround(frames_between / static_cast<double>(late.size()) + 0.5));
  e.planes_used = static_cast<int>(late.size() + early.size());
  for (const auto* set : {&late, &early})
    for (const PlanePair& p : *set) e.voxels_used += p.voxels;
  // Grows with the rate: the late planes gain against their neighbours, the
  // early ones lose. Bracketed at a factor e^8 either way over the channel.
  const auto gap = [&](double rate) {
    return pooled_log_ratio(late, rate) - pooled_log_ratio(early, rate);
  };
  const double span = 8.0 / std::max(1, planes);
  double lo = -span, hi = span;
  if (gap(lo) > 0.0 || gap(hi) < 0.0) {
    throw std::invalid_argument(
        "bleach normalisation: the passes differ by more than a factor e^8; "
        "not photobleaching of one exponential");
  }
  for (int k = 0; k < kBisectionSteps; ++k) {
    const double mid = 0.5 * (lo + hi);
    (gap(mid) < 0.0 ? lo : hi) = mid;
  }
  e.rate_per_frame = 0.5 * (lo + hi);
  e.pass_ratio = std::exp(-e.rate_per_frame * e.frames_per_pass);
  double sum = 0, sum2 = 0, weight = 0;
  for (const auto* set : {&late, &early}) {
    const double centre = std::exp(pooled_log_ratio(*set, e.rate_per_frame));
    for (const PlanePair& p : *set) {
      double n, d;
      pair_terms(p, e.rate_per_frame, n, d);
      const double w = static_cast<double>(p.voxels), r = n / d / centre;
      sum += w * r, sum2 += w * r * r, weight += w;
    }
  }
  const double mean = sum / weight;
  e.plane_ratio_sd = std::sqrt(std::max(0.0, sum2 / weight - mean * mean));
  return e;
}

void normalise_bleaching(ChannelStack& stack, const std::vector<int>& frame,
                         const BleachEstimate& e) {
  if (frame.size() != stack.planes.size()) {
    throw std::invalid_argument("bleach normalisation: one acquisition index per plane is needed");
  }
  const double top = stack.max_value;
  for (std::size_t z = 0; z < stack.planes.size(); ++z) {
    const double gain = std::exp(e.rate_per_frame * frame[z]);
    for (std::uint16_t& v : stack.planes[z]) {
      const double y = e.background + (v - e.background) * gain;
      v = static_cast<std::uint16_t>(std::clamp(std::floor(y + 0.5), 0.0, top));
    }
  }
}

}  // namespace pinhole::processing
