// The ellipse-fit measurer: intake (thresholded runs), then per object its
// box, the three families of section ellipses, the cumulative space and its
// measurement.
#include "pinhole/processing/ellipse_fit_measurer.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "segmentation/ellipse_fit_cumulative_space.hpp"
#include "segmentation/ellipse_fit_measurement.hpp"
#include "segmentation/ellipse_fit_sections.hpp"
#include "segmentation/thresholded_objects.hpp"

namespace pinhole::processing {

std::string_view to_string(EllipseCombine combine) {
  return combine == EllipseCombine::Intersection ? "intersection" : "union";
}

std::optional<EllipseCombine> parse_ellipse_combine(std::string_view text) {
  if (text == "union") return EllipseCombine::Union;
  if (text == "intersection") return EllipseCombine::Intersection;
  return std::nullopt;
}

std::ostream& operator<<(std::ostream& os, EllipseCombine combine) {
  return os << to_string(combine);
}

namespace {

// A voxel of background all round the object, so that every plane's section
// has an outline, and room for ellipses (and a spline's end caps) that reach
// past the thresholded voxels.
constexpr int kBoxMargin = 1;

void check(const Grid& grid, double z0_um, double step_z_um, const EllipseFitSettings& s) {
  if (grid.width < 1 || grid.height < 1 || grid.depth < 1) {
    throw std::invalid_argument("ellipse fit: the stack is empty");
  }
  if (!(grid.pixel_x_um > 0) || !(grid.pixel_y_um > 0) || !(step_z_um > 0) ||
      !std::isfinite(grid.pixel_x_um) || !std::isfinite(grid.pixel_y_um) ||
      !std::isfinite(step_z_um) || !std::isfinite(z0_um)) {
    throw std::invalid_argument("ellipse fit: the voxel size must be positive and finite");
  }
  if (!std::isfinite(s.iso))
    throw std::invalid_argument("ellipse fit: the iso must be a finite number");
  if (s.supersample < 1 || s.supersample > kMaxEllipseFitSupersample) {
    throw std::invalid_argument("ellipse fit: supersample must be 1 to " +
                                std::to_string(kMaxEllipseFitSupersample) + " (got " +
                                std::to_string(s.supersample) + ")");
  }
  if (!(s.min_object_um3 >= 0))
    throw std::invalid_argument("ellipse fit: min_object_um3 must be >= 0");
}

}  // namespace

struct EllipseFitMeasurer::Impl {
  Grid grid;
  double z0_um, step_z_um;
  EllipseFitSettings settings;
  segmentation::ThresholdedStack stack;

  Impl(Grid g, double z0, double step, EllipseFitSettings s)
      : grid(g),
        z0_um(z0),
        step_z_um(step),
        settings(s),
        stack(g.width, g.height, g.depth, s.iso) {}

  ObjectMeasurement measure(const segmentation::ThresholdedObject& object) const {
    const std::array<double, 3> voxel{grid.pixel_x_um, grid.pixel_y_um, step_z_um};
    const segmentation::ObjectBox box = segmentation::object_box(object, kBoxMargin);
    std::array<segmentation::SectionFamily, 3> families;
    for (int a = 0; a < 3; ++a)
      families[std::size_t(a)] = segmentation::fit_sections(box, segmentation::Axis(a), voxel);
    const segmentation::CumulativeSpace space = segmentation::cumulative_space(
        box.size, voxel, families, settings.combine, settings.spline, settings.supersample);
    const segmentation::SpaceMeasurement m = segmentation::measure_space(space);
    ObjectMeasurement o;
    o.volume_um3 = o.enclosed_volume_um3 = m.volume_um3;
    o.area_um2 = m.area_um2;
    const std::array<double, 3> origin{box.origin[0] * voxel[0], box.origin[1] * voxel[1],
                                       z0_um + box.origin[2] * voxel[2]};
    for (std::size_t a = 0; a < 3; ++a) {
      o.centroid_um[a] = origin[a] + m.centroid_um[a];
      o.bbox_min_um[a] = origin[a] + m.bbox_min_um[a];
      o.bbox_max_um[a] = origin[a] + m.bbox_max_um[a];
    }
    o.voxels = object.voxels;
    if (m.area_um2 > 0) {
      o.sphericity =
          std::cbrt(std::numbers::pi) * std::pow(6 * m.volume_um3, 2.0 / 3.0) / m.area_um2;
    }
    o.touches_border = object.lo[0] == 0 || object.lo[1] == 0 || object.lo[2] == 0 ||
                       object.hi[0] == grid.width - 1 || object.hi[1] == grid.height - 1 ||
                       object.hi[2] == grid.depth - 1;
    o.closed = true;
    o.iso = settings.iso;
    return o;
  }
};

EllipseFitMeasurer::EllipseFitMeasurer(Grid grid, double z0_um, double step_z_um,
                                       EllipseFitSettings settings) {
  check(grid, z0_um, step_z_um, settings);
  impl_ = std::make_unique<Impl>(grid, z0_um, step_z_um, settings);
}

EllipseFitMeasurer::~EllipseFitMeasurer() = default;
EllipseFitMeasurer::EllipseFitMeasurer(EllipseFitMeasurer&&) noexcept = default;
EllipseFitMeasurer& EllipseFitMeasurer::operator=(EllipseFitMeasurer&&) noexcept = default;

void EllipseFitMeasurer::push(int grid_index, const SliceView& slice) {
  impl_->stack.add(grid_index, slice);
}

bool EllipseFitMeasurer::complete() const {
  return impl_->stack.complete();
}

MeasurementResult EllipseFitMeasurer::result() const {
  if (!complete()) throw std::logic_error("ellipse fit: result() before every slice has arrived");
  MeasurementResult r;
  r.iso = impl_->settings.iso;
  r.iso_resolved = true;
  r.final = true;
  r.slices_received = impl_->grid.depth;
  for (const segmentation::ThresholdedObject& object : impl_->stack.objects()) {
    ObjectMeasurement o = impl_->measure(object);
    if (o.volume_um3 < impl_->settings.min_object_um3) {
      ++r.small_objects;
      continue;
    }
    o.id = int(r.objects.size()) + 1;
    r.objects.push_back(o);
  }
  return r;
}

}  // namespace pinhole::processing
