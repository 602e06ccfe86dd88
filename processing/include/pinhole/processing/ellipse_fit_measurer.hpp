#pragma once

// The 1998 report's ellipse-fit "cumulative space" (its section 3): each
// slice is thresholded, each object is cut into planes along z (xy planes),
// along y (xz planes) and along x (yz planes), every plane's section of the
// object gets a fitted ellipse (OpenCV's findContours and fitEllipse, in um,
// the anisotropic voxel applied), the three families of ellipses are drawn
// into a finer grid (the cumulative space, `supersample` cells per voxel
// along each axis) and combined: by union (a cell is in when any family's
// ellipse holds it; the report's "minimum operator") or by intersection (all
// three; its "maximum operator"). With `spline` each family is interpolated
// between its planes (ellipse_fit_spline: smooth along its own axis, and an
// ellipsoid's sections exactly). Volume: the cells in times a cell's volume;
// area: the marching-cubes measurer (StreamingMeasurer) on the cumulative
// space, whose cells carry a ramp across the ellipses' edges, not 0/255 steps,
// so the surface lies where the ellipses are (docs/measurement.md,
// "Segmentation (the report's methods)").
//
// A model, not a measurement of the iso-surface: every section becomes one
// filled ellipse, so cavities and concavities are filled. Its numbers are for
// ellipse-like objects (beads, chondrons); the slices are taken to be evenly
// spaced.

#include <memory>
#include <optional>
#include <ostream>
#include <string_view>

#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/slice.hpp"

namespace pinhole::processing {

enum class EllipseCombine { Union, Intersection };

std::string_view to_string(EllipseCombine combine);
std::optional<EllipseCombine> parse_ellipse_combine(
    std::string_view text);  // "union", "intersection"
std::ostream& operator<<(std::ostream& os, EllipseCombine combine);

inline constexpr int kMaxEllipseFitSupersample = 4;

struct EllipseFitSettings {
  double iso = 0;  // the threshold: a voxel is in when its value is >= iso
  EllipseCombine combine = EllipseCombine::Union;
  bool spline = false;          // interpolate each family between its planes
  int supersample = 2;          // cumulative-space cells per voxel along each axis, 1..4
  double min_object_um3 = 0.0;  // smaller objects are counted, not listed
};

class EllipseFitMeasurer {
 public:
  // grid: the stack (depth = its slice count); slice k lies at
  // z0_um + k * step_z_um. Throws std::invalid_argument on an unusable grid
  // or settings.
  EllipseFitMeasurer(Grid grid, double z0_um, double step_z_um, EllipseFitSettings settings);
  ~EllipseFitMeasurer();
  EllipseFitMeasurer(EllipseFitMeasurer&&) noexcept;
  EllipseFitMeasurer& operator=(EllipseFitMeasurer&&) noexcept;

  // Thresholds the slice at once and keeps only its runs of in-voxels, in
  // any order. Throws std::invalid_argument on a wrong size or bit depth, an
  // index out of range or given twice.
  void push(int grid_index, const SliceView& slice);
  bool complete() const;
  // Fits, combines and measures every object (face-connected voxels >= iso):
  // volume_um3 = enclosed_volume_um3 (the model has no cavities), area_um2,
  // centroid and bounding box of the cumulative space's cells, voxels of the
  // thresholded object, touches_border of those voxels. Throws
  // std::logic_error unless complete().
  MeasurementResult result() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pinhole::processing
