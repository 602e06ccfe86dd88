// Spectral unmixing, the bleed-through fit and bleach normalisation on
// synthetic stacks whose mixing and bleaching are known exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "pinhole/processing/bleach_normalisation.hpp"
#include "pinhole/processing/bleed_through_fit.hpp"
#include "pinhole/processing/spectral_unmixing.hpp"

using namespace pinhole::processing;

namespace {

// A smooth ball of signal `level` (edge blurred over ~2 voxels) in a 40 x 40 x Z stack.
double ball(int x, int y, int z, double radius) {
  const double r =
      std::sqrt((x - 20.0) * (x - 20.0) + (y - 20.0) * (y - 20.0) + (z - 20.0) * (z - 20.0));
  return 0.5 * std::erfc((r - radius) / 2.0);
}

ChannelStack empty_stack(int planes) {
  ChannelStack s;
  s.width = s.height = 40;
  s.planes.assign(static_cast<std::size_t>(planes), std::vector<std::uint16_t>(1600, 0));
  return s;
}

// A PMT's pixel: the dark level, Poisson photons of the signal, a little read noise.
std::uint16_t noisy(double dark, double signal, std::mt19937& rng) {
  std::poisson_distribution<int> photons(std::max(signal, 1e-9));
  std::normal_distribution<double> read(0.0, 0.5);
  const double v = dark + photons(rng) + read(rng);
  return static_cast<std::uint16_t>(std::clamp(std::lround(v), 0L, 255L));
}

TEST(SpectralUnmixing, RecoversEachDyeFromTheMixedChannels) {
  MixingMatrix m;
  m.m = {{{1.0, 0.3}, {0.1, 1.0}}};
  ChannelStack a = empty_stack(40), b = empty_stack(40), truth_a = empty_stack(40),
               truth_b = empty_stack(40);
  for (int z = 0; z < 40; ++z) {
    for (int i = 0; i < 1600; ++i) {
      const double sa = 150.0 * ball(i % 40, i / 40, z, 10.0),
                   sb = 90.0 * ball(i % 40, i / 40, z, 15.0) - 90.0 * ball(i % 40, i / 40, z, 11.0);
      a.planes[z][i] = static_cast<std::uint16_t>(std::lround(8.0 + sa + 0.3 * sb));
      b.planes[z][i] = static_cast<std::uint16_t>(std::lround(6.0 + 0.1 * sa + sb));
      truth_a.planes[z][i] = static_cast<std::uint16_t>(std::lround(8.0 + sa));
      truth_b.planes[z][i] = static_cast<std::uint16_t>(std::lround(6.0 + std::max(0.0, sb)));
    }
  }
  unmix_channels(a, b, m, {8.0, 6.0});
  int worst = 0;
  for (int z = 0; z < 40; ++z) {
    for (int i = 0; i < 1600; ++i) {
      worst = std::max({worst, std::abs(a.planes[z][i] - truth_a.planes[z][i]),
                        std::abs(b.planes[z][i] - truth_b.planes[z][i])});
    }
  }
  EXPECT_LE(worst, 1);  // the inputs' rounding, carried through the inverse
}

TEST(SpectralUnmixing, ClampsAtZeroAndTheTypesMaximum) {
  MixingMatrix m;
  m.m = {{{1.0, 0.5}, {0.5, 1.0}}};
  ChannelStack a = empty_stack(1), b = empty_stack(1);
  a.planes[0][0] = 255, b.planes[0][0] = 0;  // unmixed: far above 255 and below 0
  unmix_channels(a, b, m, {0.0, 0.0});
  EXPECT_EQ(a.planes[0][0], 255);
  EXPECT_EQ(b.planes[0][0], 0);
}

TEST(SpectralUnmixing, RefusesMatricesItCannotInvertWell) {
  MixingMatrix m;
  EXPECT_EQ(mixing_matrix_problem(m), "");
  m.m = {{{1.0, 1.0}, {1.0, 1.0}}};
  EXPECT_NE(mixing_matrix_problem(m).find("singular"), std::string::npos);
  m.m = {{{1.0, 0.95}, {0.95, 1.0}}};
  EXPECT_NE(mixing_matrix_problem(m).find("near-singular"), std::string::npos)
      << mixing_matrix_problem(m);
  m.m = {{{1.0, -0.2}, {0.0, 1.0}}};
  EXPECT_NE(mixing_matrix_problem(m).find("negative"), std::string::npos);
  m.m = {{{2.0, 0.0}, {0.0, 1.0}}};
  EXPECT_NE(mixing_matrix_problem(m).find("diagonal"), std::string::npos);
  m.m = {{{1.0, std::nan("")}, {0.0, 1.0}}};
  EXPECT_NE(mixing_matrix_problem(m).find("finite"), std::string::npos);
  ChannelStack a = empty_stack(1), b = empty_stack(1);
  m.m = {{{1.0, 1.0}, {1.0, 1.0}}};
  EXPECT_THROW(unmix_channels(a, b, m, {0.0, 0.0}), std::invalid_argument);
}

TEST(BleedThroughFit, MeasuresTheLeakOfANoisySingleDyeStack) {
  for (const double leak : {0.0, 0.03, 0.25}) {
    std::mt19937 rng(7);
    ChannelStack own = empty_stack(40), other = empty_stack(40);
    for (int z = 0; z < 40; ++z) {
      for (int i = 0; i < 1600; ++i) {
        const double s = 180.0 * ball(i % 40, i / 40, z, 12.0);
        own.planes[z][i] = noisy(8.0, s, rng);
        other.planes[z][i] = noisy(5.0, leak * s, rng);
      }
    }
    const BleedThroughFit fit = fit_bleed_through(own, other);
    EXPECT_NEAR(fit.slope, leak, std::max(4.0 * fit.standard_error, 2e-3)) << leak;
    EXPECT_LT(fit.standard_error, 2e-3);
    EXPECT_GT(fit.voxels, 1000u);
    // The other channel's dark level takes in the faint edge of the leaked signal.
    EXPECT_NEAR(fit.own_background, 8.0, 0.1);
    EXPECT_NEAR(fit.other_background, 5.0, 0.25);
  }
}

TEST(BleedThroughFit, RefusesAStackWithoutBrightUnsaturatedVoxels) {
  ChannelStack own = empty_stack(4), other = empty_stack(4);
  for (auto& plane : own.planes) plane.assign(plane.size(), 255);  // all saturated
  EXPECT_THROW(fit_bleed_through(own, other), std::invalid_argument);
}

// Two interleaved upward passes of a ball, the dye fading by `rate` per frame.
struct DualPass {
  ChannelStack stack, unbleached;
  std::vector<int> frame, pass;
};

DualPass dual_pass(double rate, int planes, std::uint32_t seed) {
  DualPass d{empty_stack(planes), empty_stack(planes), {}, {}};
  std::mt19937 rng(seed);
  const int per_pass = (planes + 1) / 2;
  for (int z = 0; z < planes; ++z) {
    d.pass.push_back(z % 2);
    d.frame.push_back(z % 2 == 0 ? z / 2 : per_pass + z / 2);
    for (int i = 0; i < 1600; ++i) {
      const double s = 200.0 * ball(i % 40, i / 40, z, 13.0);
      d.stack.planes[z][i] = noisy(8.0, s * std::exp(-rate * d.frame.back()), rng);
      d.unbleached.planes[z][i] = static_cast<std::uint16_t>(std::lround(8.0 + s));
    }
  }
  return d;
}

TEST(BleachNormalisation, FindsTheRateFromTheInterleavedPassesAndUndoesIt) {
  for (const double rate : {0.0, 0.004, 0.012}) {
    DualPass d = dual_pass(rate, 40, 11);
    const BleachEstimate e = estimate_bleaching(d.stack, d.frame, d.pass);
    EXPECT_NEAR(e.rate_per_frame, rate, 4e-4) << rate;
    EXPECT_EQ(e.frames_per_pass, 20);
    EXPECT_NEAR(e.pass_ratio, std::exp(-rate * 20), 0.01);
    EXPECT_GT(e.planes_used, 10);
    normalise_bleaching(d.stack, d.frame, e);
    // The plateau of the last plane through the ball's centre, back to its unbleached level.
    double sum = 0, truth = 0;
    for (int z = 17; z <= 23; ++z) {
      for (int y = 17; y <= 23; ++y) {
        for (int x = 17; x <= 23; ++x)
          sum += d.stack.planes[z][y * 40 + x], truth += d.unbleached.planes[z][y * 40 + x];
      }
    }
    EXPECT_NEAR(sum / truth, 1.0, 0.01) << rate;
  }
}

TEST(BleachNormalisation, RefusesASinglePass) {
  DualPass d = dual_pass(0.01, 20, 3);
  std::vector<int> single(20, 0), order(20);
  for (int z = 0; z < 20; ++z) order[z] = z;
  EXPECT_THROW(estimate_bleaching(d.stack, order, single), std::invalid_argument);
}

}  // namespace
