#include "measure/prefilter_3d.hpp"

#include "filters/slice_median_3d.hpp"

namespace pinhole::processing::mc {

Prefilter3D::Prefilter3D(const Grid& grid, const MeasureSettings& settings) : grid_(grid), settings_(settings) {
  if (settings.prefilter == Prefilter::Gaussian3D) {
    restart_gaussian();
  } else if (settings.prefilter == Prefilter::Median3D) {
    filter_ = std::make_unique<filters::SliceMedian3D>(grid.width, grid.height, grid.depth);
  }
}

void Prefilter3D::restart_gaussian() {
  auto g = std::make_unique<filters::SliceSmoother>(grid_.width, grid_.height, grid_.depth, grid_.pixel_x_um,
                                                    grid_.pixel_y_um, settings_.gaussian_sigma_um);
  gaussian_ = g.get();
  filter_ = std::move(g);
}

filters::SliceSmoother::Deltas Prefilter3D::clip_deltas(
    const std::vector<std::pair<std::uint32_t, float>>& restored) const {
  filters::SliceSmoother::Deltas d;
  d.reserve(restored.size());
  for (const auto& [at, value] : restored) d.emplace_back(at, value - clip_level_);
  return d;
}

void Prefilter3D::add_clip_deltas(int k, const SliceTable& slices, std::vector<float>& smoothed) const {
  if (restores_clipped()) {
    gaussian_->add_blurred_deltas(k, [&](int i) { return &slices[i].clip_deltas; }, smoothed.data());
  }
}

void Prefilter3D::rows_restored(int k, const SliceTable& slices, std::vector<std::uint8_t>& rows) const {
  if (restores_clipped()) {
    gaussian_->rows_with_deltas(k, [&](int i) { return &slices[i].clip_deltas; }, rows);
  } else {
    rows.assign(std::size_t(grid_.height), 0);
  }
}

}  // namespace pinhole::processing::mc
