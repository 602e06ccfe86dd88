// The detector's noise against theory, over many draws: the ziggurat normal,
// the photon-count / PMT-gain compound (mean, Fano factor = excess noise factor,
// zero fraction), the ADC's rounding of read noise, and the per-pixel streams.
// Every draw is seeded, so the figures are fixed; the bounds are 5 standard
// errors of the estimate (or a chi-square's 5-sigma point), not tuned to them.

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "pinhole/sim/detector_model.hpp"
#include "pinhole/sim/rng.hpp"

namespace pinhole::sim {
namespace {

double phi(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// Running moments of a sample, accumulated about `shift` (near the mean) to keep
// the central moments' cancellation small.
struct Moments {
  explicit Moments(double about = 0) : shift(about) {}
  double shift, n = 0, sum = 0, sum2 = 0, sum3 = 0, sum4 = 0;
  void add(double x) {
    x -= shift;
    n += 1;
    sum += x;
    sum2 += x * x;
    sum3 += x * x * x;
    sum4 += x * x * x * x;
  }
  double mean() const { return shift + sum / n; }
  double central(int k) const {
    const double m = sum / n;
    const double e2 = sum2 / n, e3 = sum3 / n, e4 = sum4 / n;
    if (k == 2) return e2 - m * m;
    if (k == 3) return e3 - 3 * m * e2 + 2 * m * m * m;
    return e4 - 4 * m * e3 + 6 * m * m * e2 - 3 * m * m * m * m;
  }
  double variance() const { return central(2) * n / (n - 1); }
  // Standard errors of the mean and of the variance.
  double mean_se() const { return std::sqrt(central(2) / n); }
  double variance_se() const {
    const double v = central(2);
    return std::sqrt((central(4) - v * v) / n);
  }
};

TEST(Ziggurat, LayersHaveEqualAreaAndCloseAtTheTop) {
  using detail::kZigF;
  using detail::kZigX;
  const double r = kZigX[1];
  const double v = r * kZigF[1] + std::sqrt(std::numbers::pi / 2) * std::erfc(r / std::numbers::sqrt2);
  EXPECT_NEAR(kZigX[0] * kZigF[1] / v, 1.0, 1e-14);  // the base strip stands for the tail
  for (int i = 1; i < 256; ++i) {
    EXPECT_GT(kZigX[i], kZigX[i + 1]) << i;
    EXPECT_NEAR(std::exp(-0.5 * kZigX[i] * kZigX[i]), kZigF[i], 4e-16) << i;  // both rounded once
    EXPECT_NEAR(kZigX[i] * (kZigF[i + 1] - kZigF[i]) / v, 1.0, 1e-12) << "layer " << i;
  }
  EXPECT_EQ(kZigX[256], 0.0);
  EXPECT_EQ(kZigF[256], 1.0);
}

TEST(Ziggurat, NormalHasTheMomentsAndTailsOfAStandardNormal) {
  constexpr int kDraws = 4'000'000;
  // Histogram on [-5, 5] in 0.25 steps plus the two tails, against Phi.
  constexpr int kBins = 40;
  std::vector<double> counts(kBins + 2, 0.0);
  Moments m;
  double beyond_r = 0, beyond_4 = 0;
  for (int i = 0; i < kDraws; ++i) {
    CounterRng rng(combine(0x5EED, static_cast<std::uint64_t>(i)));
    const double z = rng.ziggurat_normal();
    m.add(z);
    if (std::abs(z) > detail::kZigX[1]) ++beyond_r;  // the tail algorithm's share
    if (std::abs(z) > 4.0) ++beyond_4;
    const int bin = z < -5.0 ? 0 : z >= 5.0 ? kBins + 1 : 1 + static_cast<int>((z + 5.0) / 0.25);
    counts[bin] += 1;
  }
  const double n = kDraws;
  EXPECT_NEAR(m.mean(), 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(m.variance(), 1.0, 5 * std::sqrt(2 / n));
  EXPECT_NEAR(m.central(3), 0.0, 5 * std::sqrt(15 / n));
  EXPECT_NEAR(m.central(4), 3.0, 5 * std::sqrt(96 / n));
  const double p_r = 2 * phi(-detail::kZigX[1]), p_4 = 2 * phi(-4.0);
  EXPECT_NEAR(beyond_r, n * p_r, 5 * std::sqrt(n * p_r));
  EXPECT_NEAR(beyond_4, n * p_4, 5 * std::sqrt(n * p_4));
  double chi2 = 0;
  int dof = -1;
  for (int b = 0; b < kBins + 2; ++b) {
    const double lo = b == 0 ? -INFINITY : -5.0 + 0.25 * (b - 1);
    const double hi = b == kBins + 1 ? INFINITY : -5.0 + 0.25 * b;
    const double expected = n * (phi(hi) - phi(lo));
    if (expected < 5) continue;  // the far tails: checked by the counts above
    chi2 += (counts[b] - expected) * (counts[b] - expected) / expected;
    ++dof;
  }
  // Chi-square with dof degrees of freedom: mean dof, sd sqrt(2 dof).
  EXPECT_LT(chi2, dof + 5 * std::sqrt(2.0 * dof)) << "dof " << dof;
}

drivers::DetectorSettings mono16_at(double voltage, double offset) {
  drivers::DetectorSettings s;
  s.format = drivers::PixelFormat::Mono16;
  s.gain = voltage;
  s.offset = offset;
  return s;
}

TEST(DetectorNoise, CompoundHasTheMeanFanoFactorAndZeroFractionOfTheory) {
  // Without read noise and dark counts the pre-ADC signal is G * excess * Gamma(n / excess)
  // for n ~ Poisson(mu): mean G mu, variance F G^2 mu (Fano factor var / (G mean) = F),
  // and exactly 0 when n = 0, with probability exp(-mu).
  DetectorModelParams params;
  params.read_noise_adu = 0.0;
  params.dark_counts_per_s = 0.0;
  for (double f : {1.2, 1.5, 1.0}) {
    params.excess_noise_factor = f;
    const DetectorModel model(params);
    const auto s = mono16_at(600, 0.0);
    const double g = model.adu_per_photon(s);
    // Means on both sides of the inversion / PTRS switch at 12, and the dark level.
    for (double mu : {0.001, 0.3, 2.0, 7.5, 11.99, 12.01, 25.0, 140.0}) {
      DetectorModel::PixelNoise noise(model, s);
      const int draws = mu < 0.01 ? 4'000'000 : 400'000;
      Moments m(g * mu);
      double zeros = 0;
      for (int i = 0; i < draws; ++i) {
        CounterRng rng(combine(hash_text("compound") ^ static_cast<std::uint64_t>(mu * 1e3), i));
        const double v = noise.sample(rng, mu);
        m.add(v);
        if (v == 0.0) ++zeros;
      }
      SCOPED_TRACE(testing::Message() << "F " << f << ", mean photons " << mu);
      EXPECT_NEAR(m.mean() / g, mu, 5 * m.mean_se() / g);
      EXPECT_NEAR(m.variance() / (g * m.mean()), f, 5 * m.variance_se() / (g * m.mean()) + 5 * f * m.mean_se() / m.mean());
      const double p0 = std::exp(-mu);
      EXPECT_NEAR(zeros / draws, p0, 5 * std::sqrt(p0 * (1 - p0) / draws) + 1e-12);
    }
  }
}

TEST(DetectorNoise, ReadNoiseAddsItsVariance) {
  DetectorModelParams params;  // F 1.2, dark 500/s, read noise 0.5 ADU (x 256 in Mono16)
  const DetectorModel model(params);
  const auto s = mono16_at(500, 2000.0);
  const double g = model.adu_per_photon(s), sigma = 0.5 * 256.0;
  const double mu = 4.0 + params.dark_counts_per_s * 1e-6 * model.dwell_us(s);
  DetectorModel::PixelNoise noise(model, s);
  Moments m(2000.0 + g * mu);
  for (int i = 0; i < 1'000'000; ++i) {
    CounterRng rng(combine(hash_text("read noise"), i));
    m.add(noise.sample(rng, 4.0));
  }
  EXPECT_NEAR(m.mean(), 2000.0 + g * mu, 5 * m.mean_se());
  EXPECT_NEAR(m.variance(), 1.2 * g * g * mu + sigma * sigma, 5 * m.variance_se());
}

TEST(DetectorNoise, DarkPixelsRoundTheReadNoiseLikeTheAdc) {
  // A dark 8-bit pixel (offset 0): n = 0 but for dark counts, and the ADC rounds
  // 0.5 ADU of read noise: P(0) = Phi(1) (everything below 0.5, clipped), P(1) =
  // Phi(3) - Phi(1), P(2) = Phi(5) - Phi(3); dark counts (0.001 photons) add
  // 1e-3 of pixels at about G = 9 ADU.
  DetectorModelParams params;
  const DetectorModel model(params);
  drivers::DetectorSettings s;  // Mono8, 700 V: 9 ADU per photoelectron
  s.roi = {0, 0, 1000, 1000};
  const std::vector<float> dark(1'000'000, 0.0f);
  std::vector<std::uint8_t> pixels;
  model.digitize(dark, s, hash_text("dark frame"), pixels);
  std::vector<double> counts(256, 0.0);
  for (std::uint8_t p : pixels) counts[p] += 1;
  const double n = static_cast<double>(pixels.size());
  const double lit = 1 - std::exp(-params.dark_counts_per_s * 1e-6 * model.dwell_us(s));
  const double p[3] = {phi(1.0), phi(3.0) - phi(1.0), phi(5.0) - phi(3.0)};
  for (int k = 0; k < 3; ++k) {
    const double expected = n * (1 - lit) * p[k];
    EXPECT_NEAR(counts[k], expected, 5 * std::sqrt(expected) + 0.05 * n * lit) << "value " << k;
  }
  double above = 0;
  for (int k = 3; k < 256; ++k) above += counts[k];
  EXPECT_NEAR(above, n * lit, 5 * std::sqrt(n * lit) + 5);
}

TEST(DetectorNoise, APixelsNoiseDependsOnlyOnTheKeyAndItsIndex) {
  const DetectorModel model{DetectorModelParams{}};
  drivers::DetectorSettings s;
  s.roi = {0, 0, 64, 64};
  std::vector<float> a(64 * 64), b(64 * 64);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = static_cast<float>(i % 97) * 0.5f;
    b[i] = i % 2 ? a[i] : 3.0f * a[i] + 1.0f;  // every even pixel differs
  }
  std::vector<std::uint8_t> pa, pb, pa2;
  model.digitize(a, s, 42, pa);
  model.digitize(b, s, 42, pb);
  model.digitize(a, s, 42, pa2);
  EXPECT_EQ(pa, pa2);
  for (std::size_t i = 1; i < a.size(); i += 2) EXPECT_EQ(pa[i], pb[i]) << "pixel " << i;
  // A different key gives different noise.
  std::vector<std::uint8_t> pc;
  model.digitize(a, s, 43, pc);
  EXPECT_NE(pa, pc);
}

}  // namespace
}  // namespace pinhole::sim
