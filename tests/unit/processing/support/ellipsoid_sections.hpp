#pragma once

// The exact sections of an ellipsoid by the planes across one axis, for the
// ellipse-fit tests: {x : (x - c)^T A (x - c) <= 1}, A = R diag(1/a^2) R^T,
// cut at coordinate t along axis w is the ellipse with centre
// c_uv - B^-1 b (t - c_w) and shape matrix B^-1 (1 - g (t - c_w)^2), where B
// is A's (u, v) block, b its (u, v) x w column and g = A_ww - b^T B^-1 b.

#include <array>
#include <optional>

#include "segmentation/ellipse_fit_sections.hpp"
#include "support/phantom.hpp"

namespace pinhole::processing::testing {

// The section at t (um along `axis`), in um about the world origin; none
// past the poles.
inline std::optional<segmentation::SectionEllipse> exact_section(const Ellipsoid& e,
                                                                 segmentation::Axis axis,
                                                                 double t_um) {
  double A[3][3] = {};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) {
        A[i][j] += e.rotation[i][k] * e.rotation[j][k] / (e.semi_axes_um[k] * e.semi_axes_um[k]);
      }
    }
  }
  const auto [u, v] = segmentation::plane_axes(axis);
  const int w = int(axis);
  const double buu = A[u][u], buv = A[u][v], bvv = A[v][v];
  const double det = buu * bvv - buv * buv;
  const double iuu = bvv / det, iuv = -buv / det, ivv = buu / det;  // B^-1
  const double bu = A[u][w], bv = A[v][w];
  const double su = iuu * bu + iuv * bv, sv = iuv * bu + ivv * bv;  // B^-1 b
  const double g = A[w][w] - (bu * su + bv * sv);
  const double dt = t_um - e.center_um[std::size_t(w)];
  const double scale = 1 - g * dt * dt;
  if (scale <= 0) return std::nullopt;
  segmentation::SectionEllipse s;
  s.cu = e.center_um[std::size_t(u)] - su * dt;
  s.cv = e.center_um[std::size_t(v)] - sv * dt;
  s.suu = iuu * scale;
  s.suv = iuv * scale;
  s.svv = ivv * scale;
  return s;
}

}  // namespace pinhole::processing::testing
