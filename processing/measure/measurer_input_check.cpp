#include "measure/measurer_input_check.hpp"

#include <cmath>

#include "measure/bad_input.hpp"

namespace pinhole::processing::mc {

namespace {

constexpr int kMaxThreads = 64;  // MeasureSettings::threads

}  // namespace

const MeasureSettings& checked_measurer_input(const Grid& grid, const MeasureSettings& settings) {
  if (grid.width < 1 || grid.height < 1) {
    bad_input("grid must be at least 1x1 pixels (got ", grid.width, "x", grid.height, ")");
  }
  if (grid.depth < 2) bad_input("grid depth must be >= 2 slices to enclose a volume (got ", grid.depth, ")");
  if (!(grid.pixel_x_um > 0) || !(grid.pixel_y_um > 0) || !std::isfinite(grid.pixel_x_um) ||
      !std::isfinite(grid.pixel_y_um)) {
    bad_input("pixel size must be finite and > 0 (got ", grid.pixel_x_um, " x ", grid.pixel_y_um, " um)");
  }
  if (!(settings.axial_scale > 0) || !std::isfinite(settings.axial_scale)) {
    bad_input("axial_scale must be finite and > 0 (got ", settings.axial_scale, ")");
  }
  if (settings.iso && !std::isfinite(*settings.iso)) bad_input("iso must be finite (got ", *settings.iso, ")");
  if (settings.blur_sigma_um) {
    for (double sigma : *settings.blur_sigma_um) {
      if (!(sigma >= 0) || !std::isfinite(sigma)) {
        bad_input("blur_sigma_um must be finite and >= 0 (got ", sigma, ")");
      }
    }
  }
  if (settings.auto_iso_stride < 1 ||
      (!settings.iso && (grid.depth + settings.auto_iso_stride - 1) / settings.auto_iso_stride < 2)) {
    bad_input("auto_iso_stride must be >= 1 and leave at least 2 slices to estimate from (got ",
              settings.auto_iso_stride, " for ", grid.depth, " slices)");
  }
  if (!(settings.min_object_um3 >= 0)) {
    bad_input("min_object_um3 must be >= 0 (got ", settings.min_object_um3, ")");
  }
  if (settings.prefilter == Prefilter::Gaussian3D) {
    for (double sigma : settings.gaussian_sigma_um) {
      if (!(sigma >= 0) || !std::isfinite(sigma)) {
        bad_input("gaussian_sigma_um must be finite and >= 0 (got ", sigma, ")");
      }
    }
  }
  if (settings.threads < 1 || settings.threads > kMaxThreads) {
    bad_input("threads must be in [1, ", kMaxThreads, "] (got ", settings.threads, ")");
  }
  return settings;
}

}  // namespace pinhole::processing::mc
