#include "segmentation/ellipse_fit_cumulative_space.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "segmentation/ellipse_fit_spline.hpp"

namespace pinhole::processing::segmentation {

namespace {

// A layer's ellipse ready for the cells: centre and inverse shape matrix.
struct LayerEllipse {
  bool present = false;
  double cu = 0, cv = 0, iuu = 0, iuv = 0, ivv = 0;
};

LayerEllipse layer_ellipse(const std::optional<SectionEllipse>& e) {
  LayerEllipse l;
  if (!e || !e->valid()) return l;
  const double det = e->suu * e->svv - e->suv * e->suv;
  l.present = true;
  l.cu = e->cu;
  l.cv = e->cv;
  l.iuu = e->svv / det;
  l.iuv = -e->suv / det;
  l.ivv = e->suu / det;
  return l;
}

// The family's ellipse for each layer of cells across its axis.
std::vector<LayerEllipse> layers(const SectionFamily& family, bool spline, int supersample) {
  const int n = int(family.size()) * supersample;
  std::vector<LayerEllipse> out(static_cast<std::size_t>(n));
  const bool any =
      std::any_of(family.begin(), family.end(), [](const auto& e) { return e.has_value(); });
  if (!any) return out;
  std::optional<SectionSpline> interpolated;
  if (spline) interpolated.emplace(family);
  for (int l = 0; l < n; ++l) {
    const double t = (l + 0.5) / supersample - 0.5;  // in planes
    out[std::size_t(l)] =
        layer_ellipse(interpolated ? interpolated->at(t) : family[std::size_t(l / supersample)]);
  }
  return out;
}

// 255 inside, 0 outside, linear in the first-order distance d from the
// ellipse (F / |grad F| for F = q^T S^-1 q - 1) across a ramp `ramp_um` wide.
std::uint8_t cell_value(const LayerEllipse& e, double u, double v, double ramp_um) {
  if (!e.present) return 0;
  const double du = u - e.cu, dv = v - e.cv;
  const double gu = e.iuu * du + e.iuv * dv, gv = e.iuv * du + e.ivv * dv;
  const double f = du * gu + dv * gv - 1;
  const double g = 2 * std::sqrt(gu * gu + gv * gv);
  if (g == 0) return 255;  // the centre
  const double value = 255 * (0.5 - f / g / ramp_um);
  return std::uint8_t(std::lround(std::clamp(value, 0.0, 255.0)));
}

}  // namespace

CumulativeSpace cumulative_space(const std::array<int, 3>& box_size,
                                 const std::array<double, 3>& voxel_um,
                                 const std::array<SectionFamily, 3>& families,
                                 EllipseCombine combine, bool spline, int supersample) {
  if (supersample < 1 || supersample > kMaxEllipseFitSupersample) {
    throw std::invalid_argument("ellipse fit: supersample must be 1.." +
                                std::to_string(kMaxEllipseFitSupersample));
  }
  CumulativeSpace space;
  space.voxel_um = voxel_um;
  space.supersample = supersample;
  for (int a = 0; a < 3; ++a) {
    if (int(families[std::size_t(a)].size()) != box_size[std::size_t(a)]) {
      throw std::invalid_argument("ellipse fit: a family needs one entry per plane of the box");
    }
    space.size[std::size_t(a)] = box_size[std::size_t(a)] * supersample;
  }
  const std::size_t cells = std::size_t(space.size[0]) * space.size[1] * space.size[2];
  if (cells > kMaxCumulativeSpaceCells) {
    throw std::invalid_argument("ellipse fit: an object's cumulative space would have " +
                                std::to_string(cells) + " cells (at most " +
                                std::to_string(kMaxCumulativeSpaceCells) +
                                "): raise the iso or lower the supersampling");
  }
  const bool is_union = combine == EllipseCombine::Union;
  space.value.assign(cells, is_union ? 0 : 255);
  // Wide enough that both ends of any cell edge the surface crosses are on
  // the ramp: the marching cubes' linear interpolation then finds d = 0.
  const double ramp_um = 2 * std::max({space.cell_um(0), space.cell_um(1), space.cell_um(2)});
  std::array<std::vector<double>, 3> centre;
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < space.size[std::size_t(a)]; ++i)
      centre[std::size_t(a)].push_back(space.centre_um(a, i));
  }
  for (int a = 0; a < 3; ++a) {
    const std::vector<LayerEllipse> family = layers(families[std::size_t(a)], spline, supersample);
    const auto [au, av] = plane_axes(Axis(a));
    std::size_t at = 0;
    for (int k = 0; k < space.size[2]; ++k) {
      for (int j = 0; j < space.size[1]; ++j) {
        for (int i = 0; i < space.size[0]; ++i, ++at) {
          const int index[3] = {i, j, k};
          const std::uint8_t v = cell_value(
              family[std::size_t(index[a])], centre[std::size_t(au)][std::size_t(index[au])],
              centre[std::size_t(av)][std::size_t(index[av])], ramp_um);
          std::uint8_t& cell = space.value[at];
          cell = is_union ? std::max(cell, v) : std::min(cell, v);
        }
      }
    }
  }
  return space;
}

}  // namespace pinhole::processing::segmentation
