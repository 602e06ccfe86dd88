#pragma once

// The contrast C (plateau - background) from the rim's slope: with the blur
// known, the smoothed data's steps across the iso B + C/2 tell C without the
// interior, whose shot noise limits a plateau taken from it on small objects
// (docs/measurement.md, "Auto iso with gaussian-3d").

#include <array>
#include <optional>
#include <vector>

namespace pinhole::processing::threshold {

struct StepContrastInput {
  const std::vector<std::vector<float>>* slices = nullptr;  // smoothed, z order
  const std::vector<double>* z_um = nullptr;                 // per slice
  int width = 0, height = 0;
  double pixel_x_um = 0, pixel_y_um = 0;
  // Total blur variance per axis (the PSF's plus the smoothing's), um^2.
  std::array<double, 3> blur_variance_um2{};
  // Variance of the smoothed noise's difference between neighbours along
  // each axis at the iso (grey^2).
  std::array<double, 3> step_noise_variance{};
  double background = 0;  // B
  double start = 0;       // the first C (the interior's)
};

// C from the steps |s1 - s0| of the grid edges that cross B + C/2 (3
// fixed-point iterations of the level); nullopt without crossing edges.
std::optional<double> step_contrast(const StepContrastInput& in);

}  // namespace pinhole::processing::threshold
