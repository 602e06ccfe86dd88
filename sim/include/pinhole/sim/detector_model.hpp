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

#include <cstdint>
#include <string>
#include <vector>

#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/detector.hpp"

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

 private:
  DetectorModelParams params_;
};

}  // namespace pinhole::sim
