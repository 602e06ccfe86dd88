#include "pinhole/sim/rng.hpp"

#include <cmath>

namespace pinhole::sim {

double CounterRng::normal() {
  // Box-Muller; one of the pair is enough and keeps draws independent of parity.
  const double r = std::sqrt(-2.0 * std::log(uniform()));
  return r * std::cos(2.0 * M_PI * uniform());
}

long long CounterRng::poisson(double mean) {
  if (!(mean > 0.0)) return 0;
  if (mean < 12.0) return poisson_small(mean, std::exp(-mean));
  // PTRS: transformed rejection with squeeze, valid for mean >= 10.
  const double slam = std::sqrt(mean);
  const double loglam = std::log(mean);
  const double b = 0.931 + 2.53 * slam;
  const double a = -0.059 + 0.02483 * b;
  const double invalpha = 1.1239 + 1.1328 / (b - 3.4);
  const double vr = 0.9277 - 3.6224 / (b - 2.0);
  for (;;) {
    const double u = uniform() - 0.5;
    const double v = uniform();
    const double us = 0.5 - std::abs(u);
    const double k = std::floor((2.0 * a / us + b) * u + mean + 0.43);
    if (us >= 0.07 && v <= vr) return static_cast<long long>(k);
    if (k < 0.0 || (us < 0.013 && v > us)) continue;
    if (std::log(v) + std::log(invalpha) - std::log(a / (us * us) + b) <=
        -mean + k * loglam - std::lgamma(k + 1.0)) {
      return static_cast<long long>(k);
    }
  }
}

long long CounterRng::poisson_small(double mean, double exp_minus_mean) {
  // Sequential search of the cumulative distribution: one uniform per draw.
  double p = exp_minus_mean;
  double cumulative = p;
  const double u = uniform();
  long long k = 0;
  while (u > cumulative && k < 1000) {
    ++k;
    p *= mean / static_cast<double>(k);
    cumulative += p;
  }
  return k;
}

double CounterRng::gamma(double shape) {
  const double d = shape - 1.0 / 3.0;
  const double c = 1.0 / std::sqrt(9.0 * d);
  for (;;) {
    double x, v;
    do {
      x = normal();
      v = 1.0 + c * x;
    } while (v <= 0.0);
    v = v * v * v;
    const double u = uniform();
    if (u < 1.0 - 0.0331 * x * x * x * x) return d * v;
    if (std::log(u) < 0.5 * x * x + d * (1.0 - v + std::log(v))) return d * v;
  }
}

}  // namespace pinhole::sim
