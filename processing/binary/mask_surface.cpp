#include "pinhole/processing/mask_surface.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pinhole::processing {

namespace {

MeasureSettings mask_settings() {
  MeasureSettings s;
  s.iso = 127.5;
  s.prefilter = Prefilter::None;
  return s;
}

double checked_level(double level) {
  if (!std::isfinite(level)) throw std::invalid_argument("mask surface: the level must be finite");
  return level;
}

template <typename Pixel>
void binarise(const SliceView& slice, std::uint32_t threshold, std::vector<std::uint8_t>& mask) {
  const auto* base = static_cast<const unsigned char*>(slice.data);
  const std::size_t stride =
      slice.row_stride_bytes ? slice.row_stride_bytes : slice.width * sizeof(Pixel);
  for (int y = 0; y < slice.height; ++y) {
    const auto* row = reinterpret_cast<const Pixel*>(base + y * stride);
    std::uint8_t* out = mask.data() + static_cast<std::size_t>(y) * slice.width;
    for (int x = 0; x < slice.width; ++x) out[x] = row[x] >= threshold ? 255 : 0;
  }
}

}  // namespace

MaskSurfaceMeasurer::MaskSurfaceMeasurer(Grid grid, double step_z_um, double level)
    : grid_(grid),
      step_z_um_(step_z_um),
      threshold_(
          static_cast<std::uint32_t>(std::clamp(std::ceil(checked_level(level)), 0.0, 65536.0))),
      measurer_(grid, mask_settings()) {
  if (!(std::isfinite(step_z_um) && step_z_um > 0)) {
    throw std::invalid_argument("mask surface: the z step must be positive");
  }
}

void MaskSurfaceMeasurer::push(int grid_index, const SliceView& slice) {
  if (slice.width != grid_.width || slice.height != grid_.height ||
      (slice.bits != 8 && slice.bits != 16)) {
    throw std::invalid_argument("mask surface: slice " + std::to_string(grid_index) + " is not a " +
                                std::to_string(grid_.width) + "x" + std::to_string(grid_.height) +
                                " slice of 8 or 16 bits");
  }
  mask_.resize(static_cast<std::size_t>(grid_.width) * grid_.height);
  if (slice.bits == 16) {
    binarise<std::uint16_t>(slice, threshold_, mask_);
  } else {
    binarise<std::uint8_t>(slice, threshold_, mask_);
  }
  measurer_.push(grid_index, grid_index * step_z_um_,
                 SliceView{grid_.width, grid_.height, 8, mask_.data(), 0});
}

}  // namespace pinhole::processing
