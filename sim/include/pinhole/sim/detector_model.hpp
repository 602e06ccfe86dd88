#pragma once
// The point-scanning detector (PMT + ADC): photon counts are Poisson; each
// photoelectron is multiplied by the PMT with excess noise factor F (the summed
// charge of n photoelectrons is Gamma-distributed with mean n G and variance
// n (F - 1) G^2, so the output variance is F G times the mean); then dark
// counts, the offset, electronic read noise, rounding and ADC clipping.
//
// Gain G (ADU per photoelectron) follows the PMT voltage-like setting as
// G = adu_per_photon * (V / reference_voltage)^voltage_exponent. ADU are 8-bit
// units; a Mono16 frame digitises the same signal 256 times finer (G and the read
// noise scale by 256, the offset is in the output's own units).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/detector.hpp"
#include "pinhole/sim/rng.hpp"

namespace pinhole::sim {

struct DetectorModelParams {
  // Photons per µs of dwell from a dye of brightness 1 at full laser power, peak
  // excitation and its whole emission band (collection efficiency x QE folded in).
  double photons_per_us = 250.0;
  double adu_per_photon = 9.0;   // at reference_voltage, 8-bit ADU
  double reference_voltage = 700.0;
  double voltage_exponent = 7.0;
  double default_voltage = 700.0;  // when the settings' gain is <= 0
  double min_voltage = 300.0;
  double max_voltage = 1250.0;
  double excess_noise_factor = 1.2;
  double dark_counts_per_s = 500.0;
  double read_noise_adu = 0.5;
  double default_pixel_dwell_us = 2.0;  // when the settings' pixel_dwell_us is 0
  double line_flyback_us = 100.0;

  // "bright": the report's brighter data set (higher PMT voltage); "dim": lower voltage.
  static DetectorModelParams preset(const std::string& name);
  // preset (default "bright") plus any overrides in a detector section.
  static DetectorModelParams from_config(const drivers::ConfigNode& section);
};

class DetectorModel {
 public:
  explicit DetectorModel(const DetectorModelParams& params) : params_(params) {}
  const DetectorModelParams& params() const { return params_; }

  double voltage(const drivers::DetectorSettings& s) const {
    return s.gain > 0 ? s.gain : params_.default_voltage;
  }
  double dwell_us(const drivers::DetectorSettings& s) const {
    return s.pixel_dwell_us > 0 ? s.pixel_dwell_us : params_.default_pixel_dwell_us;
  }
  // ADU per photoelectron in the settings' pixel format.
  double adu_per_photon(const drivers::DetectorSettings& s) const;
  double frame_time_s(const drivers::DetectorSettings& s) const;

  // Turns expected photon counts (one per ROI pixel, row-major) into pixels.
  // Noise is a pure function of `noise_key` and the pixel index.
  void digitize(const std::vector<float>& expected_photons, const drivers::DetectorSettings& s,
                std::uint64_t noise_key, std::vector<std::uint8_t>& pixels) const;

  // One pixel's signal before the ADC rounds and clips it, in output ADU:
  //   offset + G * excess * Gamma(n / excess) (0 when n = 0) + read_noise * N(0, 1),
  // n ~ Poisson(expected photons + dark counts), excess = F - 1 (F = 1: G * n).
  // Draws, in this order, from `rng`: the Poisson count, the gain's gamma, the
  // read noise. digitize() gives each pixel a stream of its own.
  class PixelNoise {
   public:
    PixelNoise(const DetectorModel& model, const drivers::DetectorSettings& s);
    double sample(CounterRng& rng, double expected_photons) {
      const double mean = (expected_photons > 0.0 ? expected_photons : 0.0) + dark_;
      long long n;
      if (mean < 12.0) {
        if (mean != last_mean_) {  // background pixels share one mean: reuse its exp
          last_mean_ = mean;
          last_exp_ = std::exp(-mean);
        }
        n = rng.poisson_small(mean, last_exp_);
      } else {
        n = rng.poisson(mean);
      }
      double value = offset_;
      if (n > 0) {
        const double electrons = static_cast<double>(n);
        value += excess_ > 0.0 ? gain_ * excess_ * rng.gamma(electrons / excess_) : gain_ * electrons;
      }
      if (read_noise_ > 0.0) value += read_noise_ * rng.ziggurat_normal();
      return value;
    }

   private:
    double offset_, gain_, read_noise_, dark_, excess_;
    double last_mean_ = -1.0, last_exp_ = 1.0;
  };

  // The ADC: rounds half up and clips to [0, max_value] (NaN gives 0). Without
  // branches: with read noise, which side of 0 a dark pixel falls is a coin toss.
  static int adc_round(double value, int max_value) {
#if defined(__SSE2__)
    __m128d v = _mm_max_sd(_mm_set_sd(value + 0.5), _mm_setzero_pd());  // NaN: the 0
    v = _mm_min_sd(v, _mm_set_sd(static_cast<double>(max_value)));
    return _mm_cvttsd_si32(v);
#else
    return static_cast<int>(std::min(std::max(0.0, value + 0.5), static_cast<double>(max_value)));
#endif
  }

 private:
  DetectorModelParams params_;
};

}  // namespace pinhole::sim
