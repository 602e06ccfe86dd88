#pragma once

// Ellipse fitting per direction, the first step of the report's cumulative
// space: an object's box is cut into planes across one axis (xy planes along
// z, xz planes along y, yz planes along x), and each plane's section of the
// object gets one fitted ellipse, in micrometres (the anisotropic voxel
// applied), or none where the plane misses the object.

#include <array>
#include <optional>
#include <vector>

#include "segmentation/thresholded_objects.hpp"

namespace pinhole::processing::segmentation {

// The axis a family of planes is stacked along: planes across X are yz
// planes, across Y xz planes, across Z xy planes (the slices).
enum class Axis { X = 0, Y = 1, Z = 2 };

// The in-plane axes (u, v) of planes across `axis`: across Z (x, y), across
// Y (x, z), across X (y, z).
std::array<int, 2> plane_axes(Axis axis);

// {p : (p - c)^T S^-1 (p - c) <= 1} in a plane's (u, v) coordinates, um,
// about the box's voxel (0, 0, 0); S = R diag(a^2, b^2) R^T is the shape
// matrix (a, b the semi-axes). Parameters that an ellipsoid's parallel
// sections change smoothly: the centre moves linearly and S scales by a
// quadratic in the plane's position (ellipse_fit_spline.hpp uses that).
struct SectionEllipse {
  double cu = 0, cv = 0;
  double suu = 0, suv = 0, svv = 0;
  double area_um2() const;
  bool valid() const;  // finite, positive definite
};

// How each plane's ellipse was found, for tests and diagnostics.
struct SectionFitCounts {
  int fitted = 0;   // cv::fitEllipse on the section's outline
  int moments = 0;  // too small or too thin for that: the section's moment ellipse
};

// One entry per plane of the box across `axis` (box.size[axis] of them).
// voxel_um: the voxel's size along x, y, z.
std::vector<std::optional<SectionEllipse>> fit_sections(const ObjectBox& box, Axis axis,
                                                        const std::array<double, 3>& voxel_um,
                                                        SectionFitCounts* counts = nullptr);

}  // namespace pinhole::processing::segmentation
