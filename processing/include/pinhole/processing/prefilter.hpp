#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string_view>

namespace pinhole::processing {

// Smoothing applied to each slice before it is measured.
enum class Prefilter {
  None,
  Median2D,  // 3x3 median per slice (the 1998 report's choice): removes shot-noise spikes
  // Separable 3-D Gaussian, sigma in um (MeasureSettings::gaussian_sigma_um),
  // over a look-ahead of the slices within 3 sigma_z; its blur is corrected
  // with the PSF's (docs/measurement.md).
  Gaussian3D,
  // 3x3x3 median over the slice and its two neighbours: spikes removed across
  // slices too, edges kept in place (no blur to correct).
  Median3D,
};

std::string_view to_string(Prefilter filter);
std::optional<Prefilter> parse_prefilter(std::string_view text);  // "none", "median-2d",
                                                                  // "gaussian-3d", "median-3d"
std::ostream& operator<<(std::ostream& os, Prefilter filter);

// 3x3 median of a w x h image (row-major, tightly packed); at the border the
// window is the part of it inside the image (a median of 4 or 6 values, taking
// the upper middle one).
void median_3x3(const std::uint8_t* src, std::uint8_t* dst, int width, int height);
void median_3x3(const std::uint16_t* src, std::uint16_t* dst, int width, int height);

}  // namespace pinhole::processing
