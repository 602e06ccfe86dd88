#include "pinhole/sim/detector_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "pinhole/sim/rng.hpp"

namespace pinhole::sim {

DetectorModelParams DetectorModelParams::preset(const std::string& name) {
  DetectorModelParams p;
  if (name == "dim") {
    // Same photons, lower voltage: the plateau sits around 60 % of the bright one.
    p.default_voltage = 650.0;
  }
  return p;
}

DetectorModelParams DetectorModelParams::from_config(const drivers::ConfigNode& section) {
  DetectorModelParams p = preset(section.choice_or("preset", {"bright", "dim"}, "bright"));
  auto set = [&](const char* key, double& value, double min, double max) {
    if (section.has(key)) value = section.number_in(key, min, max);
  };
  set("photons_per_us", p.photons_per_us, 0.0, 1e9);
  set("adu_per_photon", p.adu_per_photon, 1e-6, 1e6);
  set("reference_voltage", p.reference_voltage, 1.0, 1e5);
  set("voltage_exponent", p.voltage_exponent, 0.0, 20.0);
  set("min_voltage", p.min_voltage, 0.0, 1e5);
  set("max_voltage", p.max_voltage, 0.0, 1e5);
  set("default_voltage", p.default_voltage, 0.0, 1e5);
  set("excess_noise_factor", p.excess_noise_factor, 1.0, 2.0);
  set("dark_counts_per_s", p.dark_counts_per_s, 0.0, 1e9);
  set("read_noise_adu", p.read_noise_adu, 0.0, 1e4);
  set("default_pixel_dwell_us", p.default_pixel_dwell_us, 0.01, 1e6);
  set("line_flyback_us", p.line_flyback_us, 0.0, 1e6);
  if (!(p.min_voltage < p.max_voltage)) section.child("max_voltage").fail("must be > min_voltage");
  if (p.default_voltage < p.min_voltage || p.default_voltage > p.max_voltage) {
    section.fail(fmt::format("default_voltage {} is outside [min_voltage, max_voltage] = [{}, {}]",
                             p.default_voltage, p.min_voltage, p.max_voltage));
  }
  return p;
}

double DetectorModel::adu_per_photon(const drivers::DetectorSettings& s) const {
  const double g = params_.adu_per_photon *
                   std::pow(voltage(s) / params_.reference_voltage, params_.voltage_exponent);
  return s.format == drivers::PixelFormat::Mono16 ? 256.0 * g : g;
}

double DetectorModel::frame_time_s(const drivers::DetectorSettings& s) const {
  const double line_us = s.roi.width * dwell_us(s) + params_.line_flyback_us;
  return 1e-6 * line_us * s.roi.height;
}

void DetectorModel::digitize(const std::vector<float>& expected, const drivers::DetectorSettings& s,
                             std::uint64_t noise_key, std::vector<std::uint8_t>& pixels) const {
  const bool wide = s.format == drivers::PixelFormat::Mono16;
  const int max_value = wide ? 65535 : 255;
  PixelNoise noise(*this, s);
  pixels.resize(expected.size() * (wide ? 2 : 1));
  // Every pixel draws from its own stream, keyed by the pixel's index: its noise
  // depends on nothing else (not on the order of rendering, nor on threads).
  // Background pixels share one mean: PixelNoise keeps its exp(-mean).
  if (wide) {
    for (std::size_t i = 0; i < expected.size(); ++i) {
      CounterRng rng(combine(noise_key, i));
      const auto v = static_cast<std::uint16_t>(adc_round(noise.sample(rng, expected[i]), max_value));
      std::memcpy(pixels.data() + 2 * i, &v, 2);
    }
  } else {
    for (std::size_t i = 0; i < expected.size(); ++i) {
      CounterRng rng(combine(noise_key, i));
      pixels[i] = static_cast<std::uint8_t>(adc_round(noise.sample(rng, expected[i]), max_value));
    }
  }
}

DetectorModel::PixelNoise::PixelNoise(const DetectorModel& model, const drivers::DetectorSettings& s)
    : offset_(s.offset),
      gain_(model.adu_per_photon(s)),
      read_noise_(model.params().read_noise_adu * (s.format == drivers::PixelFormat::Mono16 ? 256.0 : 1.0)),
      dark_(model.params().dark_counts_per_s * 1e-6 * model.dwell_us(s)),
      excess_(model.params().excess_noise_factor - 1.0) {}

}  // namespace pinhole::sim
