// The simulator's physics: each effect measured from rendered images, never
// by reading parameters back.

#include <chrono>
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "pinhole/sim/sim_devices.hpp"
#include "test_profile.hpp"

namespace pinhole::sim {
namespace {

using namespace std::chrono_literals;
using testing::make_rig;
using testing::mean_in;
using testing::profile_text;
using testing::snap;
using testing::write_temp;

// A specimen file with one bead at `centre` (no bleaching unless given).
std::string bead_file(const std::string& name, double diameter_um, const std::string& dyes,
                      const std::string& centre = "[49.8, 49.8, 9.2]",
                      const std::string& extra = "") {
  return write_temp(name + ".yaml", "name: " + name + "\n" + extra + "objects:\n  - type: bead\n    centre_um: " +
                                        centre + "\n    diameter_um: " + std::to_string(diameter_um) +
                                        "\n    dyes: [" + dyes + "]\n");
}

// `text` with its objective replaced.
std::string with_objective(std::string text, const std::string& objective) {
  const std::string from = "{na: 1.4, immersion_index: 1.518}";
  return text.replace(text.find(from), from.size(), objective);
}

// Full width at half maximum of a sampled profile with a single peak (linear interpolation).
double fwhm(const std::vector<double>& x, const std::vector<double>& v) {
  const std::size_t peak = std::max_element(v.begin(), v.end()) - v.begin();
  const double half = 0.5 * v[peak];
  std::size_t lo = peak, hi = peak;
  while (lo > 0 && v[lo - 1] >= half) --lo;
  while (hi + 1 < v.size() && v[hi + 1] >= half) ++hi;
  EXPECT_GT(lo, 0u);
  EXPECT_LT(hi + 1, v.size());
  const double left = x[lo - 1] + (half - v[lo - 1]) / (v[lo] - v[lo - 1]) * (x[lo] - x[lo - 1]);
  const double right = x[hi] + (half - v[hi]) / (v[hi + 1] - v[hi]) * (x[hi + 1] - x[hi]);
  return right - left;
}

drivers::LightPathSettings channel(double line_nm, double min_nm, double max_nm, double power = 10) {
  drivers::LightPathSettings light;
  light.laser_line_nm = line_nm;
  light.laser_power_pct = power;
  light.emission_min_nm = min_nm;
  light.emission_max_nm = max_nm;
  return light;
}
const auto kGreen = channel(488, 500, 550);
const auto kRed = channel(561, 600, 660);

TEST(Psf, FwhmOfASubResolutionBeadMatchesTheFormulaForBothDyes) {
  // 40 nm beads on a 20 nm grid: the image of the bead is the PSF.
  struct Case {
    const char* dye;
    drivers::LightPathSettings light;
    double emission_nm;
  };
  for (const Case& c : {Case{"CMFDA", kGreen, 517.0}, Case{"Texas Red", kRed, 615.0}}) {
    auto rig = make_rig(profile_text("  pixel_um: 0.02\n  field_px: [64, 64]\n", "", "",
                                     bead_file("point", 0.04, c.dye, "[0.64, 0.64, 5.0]")));
    const auto& renderer = rig.world->renderer();
    std::vector<double> x, lateral, z, axial;
    const auto row = renderer.render(5.0, c.light, {0, 32, 64, 1}, 2.0, 250, {});
    for (int i = 0; i < 64; ++i) {
      x.push_back(i * 0.02);
      lateral.push_back(row[i]);
    }
    for (int k = -40; k <= 40; ++k) {
      z.push_back(5.0 + 0.02 * k);
      axial.push_back(renderer.render(z.back(), c.light, {32, 32, 1, 1}, 2.0, 250, {})[0]);
    }
    // Textbook widths, NA 1.4 oil, pinhole 1 AU.
    const double n = 1.518, na = 1.4;
    const double lateral_formula = 0.51 * c.light.laser_line_nm * 1e-3 / na;
    const double axial_formula = 0.88 * c.emission_nm * 1e-3 / (n - std::sqrt(n * n - na * na));
    EXPECT_NEAR(fwhm(x, lateral) / lateral_formula, 1.0, 0.05) << c.dye;
    EXPECT_NEAR(fwhm(z, axial) / axial_formula, 1.0, 0.05) << c.dye;
  }
}

TEST(Detector, PhotonTransferCurveGivesBackTheGain) {
  // Variance against mean over the bead's flat interior at several laser powers:
  // slope = F * G (excess noise factor times ADU per photoelectron).
  auto rig = make_rig(profile_text("", "", "  read_noise_adu: 0.5\n", bead_file("ptc", 30, "CMFDA")));
  drivers::DetectorSettings s;
  s.format = drivers::PixelFormat::Mono16;
  s.gain = 400;  // low enough that 16 bits never clip
  s.offset = 1000;
  s.roi = {206, 206, 100, 100};  // deep inside the 30 µm bead
  rig.detector->configure(s);
  std::vector<double> means, variances;
  for (double power : {2.0, 5.0, 10.0, 20.0, 40.0}) {
    rig.light_path->configure(channel(488, 500, 550, power));
    const auto frame = snap(rig, 9.2);
    double sum = 0, sum2 = 0;
    for (std::uint32_t y = 0; y < frame.height; ++y)
      for (std::uint32_t x = 0; x < frame.width; ++x) {
        const double v = frame.value(x, y);
        sum += v;
        sum2 += v * v;
      }
    const double n = frame.width * frame.height;
    means.push_back(sum / n - s.offset);
    variances.push_back(sum2 / n - (sum / n) * (sum / n));
  }
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < means.size(); ++i) {
    mx += means[i] / means.size();
    my += variances[i] / means.size();
  }
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < means.size(); ++i) {
    sxy += (means[i] - mx) * (variances[i] - my);
    sxx += (means[i] - mx) * (means[i] - mx);
  }
  const double slope = sxy / sxx;
  const double configured_gain = 256.0 * 9.0 * std::pow(400.0 / 700.0, 7.0);  // Mono16 ADU per e-
  EXPECT_NEAR(slope / 1.2 / configured_gain, 1.0, 0.03);
}

// The simulator's spectral model (sim/spectra.hpp), written out again here so the
// test checks the rendered images against the spectra, not the code against itself.
double excitation_model(const drivers::SpectralBand& b, double nm) {
  const double s = b.fwhm_nm / 2.3548200450309493, d = nm - b.peak_nm;
  return d >= -s ? std::exp(-0.5 * d * d / (s * s)) : std::exp(-0.5) * std::exp((d + s) / (2.0 * s));
}
double emission_model(const drivers::SpectralBand& b, double lo, double hi) {
  // Numerical integration of the tailed band on a 0.01 nm grid.
  const double s = b.fwhm_nm / 2.3548200450309493;
  auto density = [&](double nm) {
    const double d = nm - b.peak_nm;
    return d <= s ? std::exp(-0.5 * d * d / (s * s)) : std::exp(-0.5) * std::exp(-(d - s) / (1.5 * s));
  };
  double in = 0, total = 0;
  for (double nm = b.peak_nm - 12 * s; nm < b.peak_nm + 40 * s; nm += 0.01) {
    total += density(nm);
    if (nm >= lo && nm < hi) in += density(nm);
  }
  return in / total;
}

TEST(Spectra, BleedThroughBetweenChannelsMatchesTheSpectra) {
  // CMFDA's red emission tail leaks into a red band under 488 nm excitation; Texas Red
  // is cross-excited by 488 nm through its blue excitation shoulder.
  const auto red_488 = channel(488, 600, 660, 50);
  struct Case {
    const char* dye;
    drivers::LightPathSettings own, other;
  };
  for (const Case& c : {Case{"CMFDA", channel(488, 500, 550, 50), red_488},
                        Case{"Texas Red", channel(561, 600, 660, 50), red_488}}) {
    auto rig = make_rig(profile_text("", "", "", bead_file("bleed", 30, c.dye)));
    drivers::DetectorSettings s;
    s.format = drivers::PixelFormat::Mono16;
    s.gain = 400;
    s.offset = 100;
    s.roi = {206, 206, 100, 100};
    rig.detector->configure(s);
    rig.light_path->configure(c.own);
    const double own = mean_in(snap(rig, 9.2), 0, 0, 99, 99) - s.offset;
    rig.light_path->configure(c.other);
    const double other = mean_in(snap(rig, 9.2), 0, 0, 99, 99) - s.offset;
    const drivers::Dye& d = *rig.world->dyes().find(c.dye);
    auto expected_signal = [&](const drivers::LightPathSettings& l) {
      return excitation_model(d.excitation, l.laser_line_nm) *
             emission_model(d.emission, l.emission_min_nm, l.emission_max_nm);
    };
    const double expected = expected_signal(c.other) / expected_signal(c.own);
    EXPECT_GT(expected, 0.01) << c.dye;  // a leak worth measuring
    EXPECT_NEAR((other / own) / expected, 1.0, 0.05) << c.dye;
  }
}

TEST(Optics, ApparentAxialSizeFollowsTheRefractiveIndexRatio) {
  // Half-maximum axial extent of the bead along the centre pixel, in stage z.
  auto extent = [](const std::string& indices) {
    auto mismatched = make_rig(with_objective(profile_text(), indices));
    std::vector<double> z, v;
    for (double stage = -1.0; stage <= 22.0; stage += 0.02) {
      z.push_back(stage);
      v.push_back(mismatched.world->renderer().render(mismatched.world->focus_true_z_um(stage), kGreen,
                                                      {256, 256, 1, 1}, 2.0, 250, {})[0]);
    }
    return fwhm(z, v);
  };
  const double matched = extent("{na: 1.4, immersion_index: 1.518, sample_index: 1.518}");
  const double water = extent("{na: 1.4, immersion_index: 1.518, sample_index: 1.33}");
  EXPECT_NEAR(matched, 15.0, 0.05);
  EXPECT_NEAR(water / matched, 1.518 / 1.33, 0.005);
}

TEST(Bleaching, DecayPerExposureMatchesTheConfiguredRate) {
  const double rate = 0.5;  // per unit dose
  auto rig = make_rig(profile_text("", "", "", bead_file("bleach", 30, "CMFDA", "[49.8, 49.8, 9.2]",
                                                          "bleaching: {CMFDA: 0.5}\n")));
  drivers::DetectorSettings s;
  s.format = drivers::PixelFormat::Mono16;
  s.gain = 400;
  s.offset = 100;
  s.pixel_dwell_us = 2.0;
  s.roi = {206, 206, 100, 100};
  rig.detector->configure(s);
  rig.light_path->configure(kGreen);
  std::vector<double> log_signal;
  for (int k = 0; k < 8; ++k) log_signal.push_back(std::log(mean_in(snap(rig, 9.2), 0, 0, 99, 99) - s.offset));
  const drivers::Dye& cmfda = *rig.world->dyes().find("CMFDA");
  const double dose = 0.1 * excitation_model(cmfda.excitation, 488) * 2.0;
  const double per_frame = (log_signal.back() - log_signal.front()) / 7.0;
  EXPECT_NEAR(per_frame / (-rate * dose), 1.0, 0.05);
}

TEST(Stage, BacklashIsVisibleInTheReadBackWhenTheDirectionReverses) {
  auto rig = make_rig(profile_text("", "  backlash_um: 0.05\n  position_noise_um: 0\n"));
  auto clock = rig.context->clock();
  auto settle = [&](double z) {
    rig.stage->move_to(z);
    while (rig.stage->is_moving()) clock->sleep_for_s(0.001);
    return rig.stage->position_um();
  };
  const double up = settle(5.0);    // approached from below
  settle(6.0);
  const double down = settle(5.0);  // approached from above
  EXPECT_NEAR(up, 5.0, 0.001);
  EXPECT_NEAR(down - up, 0.05, 0.0015);
  EXPECT_NEAR(settle(5.5) - 5.5, 0.0, 0.001);  // reversed again: back on target
}

TEST(Stage, PositionNoiseAndEncoderResolutionShowInTheReadBack) {
  auto rig = make_rig(profile_text("", "  position_noise_um: 0.01\n  encoder_resolution_um: 0.005\n  backlash_um: 0\n"));
  auto clock = rig.context->clock();
  double sum2 = 0;
  for (int k = 0; k < 200; ++k) {
    rig.stage->move_to(k % 2 ? 4.0 : 3.0);
    while (rig.stage->is_moving()) clock->sleep_for_s(0.001);
    const double r = rig.stage->position_um();
    EXPECT_NEAR(std::remainder(r, 0.005), 0.0, 1e-9);  // quantised
    sum2 += std::pow(r - (k % 2 ? 4.0 : 3.0), 2);
  }
  EXPECT_NEAR(std::sqrt(sum2 / 200), std::sqrt(0.01 * 0.01 + 0.005 * 0.005 / 12), 0.002);
}

TEST(Stage, AFrameTakenBeforeSettlingIsAtTheWrongZAndTheReadBackShowsIt) {
  auto rig = make_rig(profile_text("", "  speed_um_per_s: 100\n"));
  drivers::DetectorSettings s;
  s.offset = 10;
  s.roi = {236, 236, 40, 40};
  rig.detector->configure(s);
  rig.detector->start();
  rig.stage->move_to(9.2);  // 92 ms ramp from 0
  const double readback = rig.stage->position_um();
  rig.detector->trigger();  // far too early: the focus is still below the bead
  const auto early = rig.detector->grab(1000ms);
  rig.detector->stop();
  EXPECT_LT(readback, 0.5);
  EXPECT_NEAR(mean_in(early, 0, 0, 39, 39), 10.0, 2.0);   // background only
  EXPECT_GT(mean_in(snap(rig, 9.2), 0, 0, 39, 39), 100.0);  // the settled frame sees the bead
}

TEST(Noise, SameSeedSameBitsWhateverTheOrderDifferentSeedDifferentNoise) {
  const std::string specimen = bead_file("plain", 15, "CMFDA");  // no bleaching: order cannot matter
  auto frames = [&](int seed, std::vector<double> zs) {
    auto rig = make_rig(profile_text("", "", "", specimen, seed));
    drivers::DetectorSettings s;
    s.roi = {200, 200, 112, 112};
    s.offset = 5;
    rig.detector->configure(s);
    std::map<double, std::vector<std::uint8_t>> out;
    for (double z : zs) out[z] = snap(rig, z).pixels;
    return out;
  };
  const auto a = frames(11, {3.0, 6.0, 9.0});
  const auto b = frames(11, {9.0, 6.0, 3.0});
  const auto c = frames(12, {3.0, 6.0, 9.0});
  for (double z : {3.0, 6.0, 9.0}) {
    EXPECT_EQ(a.at(z), b.at(z)) << "z " << z;
    EXPECT_NE(a.at(z), c.at(z)) << "z " << z;
  }
  // Repeating an exposure gives fresh noise, not a copy.
  auto rig = make_rig(profile_text("", "", "", specimen, 11));
  EXPECT_NE(snap(rig, 9.0).pixels, snap(rig, 9.0).pixels);
}

TEST(Layers, TwoChannelsShowTheAlternatingLayers) {
  auto rig = make_rig(profile_text("", "", "", "bead-layered.yaml"));
  drivers::DetectorSettings s;
  s.format = drivers::PixelFormat::Mono16;
  s.roi = {256, 256, 40, 1};  // from the centre outwards along x
  rig.detector->configure(s);
  std::map<std::string, std::vector<double>> profile;
  for (const auto& [name, light] : {std::pair{"green", kGreen}, std::pair{"red", channel(561, 600, 660, 60)}}) {
    rig.light_path->configure(light);
    const auto frame = snap(rig, 9.2);
    for (std::uint32_t i = 0; i < frame.width; ++i) profile[name].push_back(frame.value(i, 0));
  }
  // Mid-layer radii: core 0.75 (green), 2.25 (red), 3.75 (green), 5.25 (red), 6.75 (green) µm.
  for (int k = 0; k < 5; ++k) {
    const int px = static_cast<int>(std::lround((0.75 + 1.5 * k) / 0.1946));
    const bool green = k % 2 == 0;
    const double g = profile["green"][px], r = profile["red"][px];
    if (green) {
      EXPECT_GT(g, 3 * r) << "layer " << k + 1;
    } else {
      EXPECT_GT(r, 3 * g) << "layer " << k + 1;
    }
  }
}

TEST(Layers, ChondronShowsTheCellInGreenAndTheCapsuleInRed) {
  auto rig = make_rig(profile_text("", "", "", "chondron.yaml"));
  drivers::DetectorSettings s;
  s.format = drivers::PixelFormat::Mono16;
  s.gain = 400;
  s.roi = {0, 254, 512, 5};  // rows through the centre, averaged
  rig.detector->configure(s);
  std::map<std::string, std::vector<double>> row;
  for (const auto& [name, light] : {std::pair{"green", channel(488, 500, 550, 100)},
                                    std::pair{"red", channel(561, 600, 660, 100)}}) {
    rig.light_path->configure(light);
    const auto frame = snap(rig, 9.2);
    for (std::uint32_t i = 0; i < frame.width; ++i) row[name].push_back(mean_in(frame, i, 0, i, 4));
  }
  // Along the row: red capsule, green cell, red capsule, in that order.
  int first_red = -1, first_green = -1, last_green = -1, last_red = -1;
  const double g_max = *std::max_element(row["green"].begin(), row["green"].end());
  const double r_max = *std::max_element(row["red"].begin(), row["red"].end());
  for (int i = 0; i < 512; ++i) {
    if (row["red"][i] > 0.5 * r_max) { if (first_red < 0) first_red = i; last_red = i; }
    if (row["green"][i] > 0.5 * g_max) { if (first_green < 0) first_green = i; last_green = i; }
  }
  EXPECT_LT(first_red, first_green);
  EXPECT_LT(last_green, last_red);
  EXPECT_LT(row["red"][256], 0.2 * r_max);    // no capsule dye in the cell
  EXPECT_GT(row["green"][256], 0.8 * g_max);  // the cell is full of CMFDA
}

TEST(Detector, DimPresetReadsLowerByTheVoltageLaw) {
  auto level = [](const char* preset) {
    auto rig = make_rig(profile_text("", "", std::string("  preset: ") + preset + "\n",
                                     bead_file("preset", 30, "CMFDA")));
    drivers::DetectorSettings s;  // gain 0: the preset's voltage
    s.format = drivers::PixelFormat::Mono16;
    s.roi = {206, 206, 100, 100};
    rig.detector->configure(s);
    rig.light_path->configure(channel(488, 500, 550, 1));
    return mean_in(snap(rig, 9.2), 0, 0, 99, 99);
  };
  EXPECT_NEAR(level("dim") / level("bright"), std::pow(650.0 / 700.0, 7.0), 0.02);
}

TEST(Optics, SignalAttenuatesWithDepthAtTheConfiguredRate) {
  auto rig = make_rig(with_objective(profile_text("", "", "", bead_file("deep", 60, "CMFDA", "[49.8, 49.8, 30]")),
                                     "{na: 1.4, immersion_index: 1.518, attenuation_per_um: 0.02}"));
  drivers::DetectorSettings s;
  s.format = drivers::PixelFormat::Mono16;
  s.gain = 400;
  s.offset = 100;
  s.roi = {206, 206, 100, 100};
  rig.detector->configure(s);
  const double shallow = mean_in(snap(rig, 10.0), 0, 0, 99, 99) - 100;
  const double deep = mean_in(snap(rig, 40.0), 0, 0, 99, 99) - 100;
  EXPECT_NEAR(deep / shallow, std::exp(-0.02 * 30.0), 0.01);
}

}  // namespace
}  // namespace pinhole::sim
