// The censored step fit against synthetic rim profiles of known contrast,
// blur and shot noise, clipped at 255: half to most of the step above the
// clip (docs/measurement.md, "Clipped objects").

#include "threshold/censored_step_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

namespace pinhole::processing::threshold {
namespace {

double Phi(double z) {
  return 0.5 * std::erfc(-z / std::numbers::sqrt2);
}

TEST(CensoredStepFit, CensoredMeanMatchesSampling) {
  std::mt19937_64 rng(7);
  for (double mean : {150.0, 240.0, 255.0, 300.0}) {
    const double variance = 900;
    std::normal_distribution<double> x(mean, std::sqrt(variance));
    double sum = 0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) sum += std::min(255.0, x(rng));
    EXPECT_NEAR(censored_mean(mean, variance, 255), sum / n, 0.15) << mean;
  }
}

// Axial rim profiles (sigma 0.297 um on 0.2622 um slices) along grid
// lines at up to 35 degrees from the normal, each taken from where a
// smoothed field crosses a level: -0.6 sigma from the edge, scattered by
// 0.02 um. Noise: Poisson photons (`photons` in the unclipped plateau)
// times the gain, rounded and clipped at 255.
std::vector<CensoredProfile> profiles(double contrast, double photons, int count,
                                      std::uint64_t seed, CensoredFitSettings& s) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double sigma = 0.297, spacing = 0.2622, tau = 0.02;
  std::normal_distribution<double> scatter(0, tau);
  const double b = 10, gain = contrast / photons, k = -0.6;  // grey levels per photon
  s.background = b;
  s.top = 255;
  s.background_variance = gain * b;
  s.gain = gain;
  std::vector<CensoredProfile> out;
  for (int l = 0; l < count; ++l) {
    CensoredProfile p;
    p.sigma_um = sigma;
    p.scatter_variance_um2 = tau * tau;
    p.position_scale_um = sigma;
    const double cosine = std::cos(35 * std::numbers::pi / 180 * u(rng));
    const double edge = k * sigma + scatter(rng), first = u(rng) * spacing;
    for (int i = -6; i <= 6; ++i) {
      const double d = (i * spacing + first) * cosine;
      const double mean = b + contrast * Phi((edge - d) / sigma);
      const double x = gain * std::poisson_distribution<int>(mean / gain)(rng);
      p.distance_um.push_back(d);
      p.value.push_back(std::min(255.0, std::round(x)));
    }
    out.push_back(std::move(p));
  }
  return out;
}

double worst_error(double photons, std::uint64_t seed, int count = 1500) {
  double worst = 0;
  for (double contrast : {300.0, 521.0, 640.0}) {
    CensoredFitSettings s;
    const auto p = profiles(contrast, photons, count, seed++, s);
    const CensoredFit fit = fit_censored_steps(p, s);
    EXPECT_TRUE(fit.ok) << fit.failure;
    EXPECT_GT(fit.clipped, 0u);
    worst = std::max(worst, std::abs(fit.contrast / contrast - 1));
  }
  return worst;
}

// The gain read from the residuals, from a start at half of it (30 photons:
// the contrast then within 4 %).
TEST(CensoredStepFit, ReadsTheGainFromTheResiduals) {
  CensoredFitSettings s;
  const auto p = profiles(521, 30, 1500, 5, s);
  const double gain = s.gain;
  s.gain *= 0.5;
  s.estimate_gain = true;
  const CensoredFit fit = fit_censored_steps(p, s);
  ASSERT_TRUE(fit.ok) << fit.failure;
  std::printf("censored step fit: gain %.2f read as %.2f, contrast 521 as %.1f\n", gain, fit.gain,
              fit.contrast);
  EXPECT_NEAR(fit.gain, gain, 0.1 * gain);
  EXPECT_NEAR(fit.contrast, 521, 0.04 * 521);
}

// Contrasts from just above the clip to 2.5 times the range, Poisson
// photons: within 1 % at 60 photons in the plateau. At 15 the counts near
// the clip are skewed where the model takes them as Gaussian, and the fit
// reads up to 3 % off.
TEST(CensoredStepFit, RecoversTheContrastFromTheUnclippedRim) {
  const double at_60 = worst_error(60, 11), at_15 = worst_error(15, 21);
  std::printf(
      "censored step fit, Poisson photons: worst contrast error %.2f %% at 60, %.2f %% at 15\n",
      100 * at_60, 100 * at_15);
  EXPECT_LT(at_60, 0.01);
  EXPECT_LT(at_15, 0.03);
}

TEST(CensoredStepFit, RefusesTooFewProfiles) {
  CensoredFitSettings s;
  const auto p = profiles(500, 30, 5, 3, s);
  const CensoredFit fit = fit_censored_steps(p, s);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.failure.find("too few"), std::string::npos);
}

}  // namespace
}  // namespace pinhole::processing::threshold
