#pragma once

// Interpolation between slices (the report's "spline curves ... allow a
// higher resolution"): a family's section ellipses are joined along the
// family's axis by not-a-knot cubic splines of the ellipse's centre and shape
// matrix, so the reconstructed body is smooth in the scan direction instead of
// a stack of elliptic slabs. Those parameters are exact for an ellipsoid: its
// parallel sections' centres move linearly and their shape matrices scale by
// a quadratic (ellipse_fit_sections.hpp), which a not-a-knot spline through
// three or more planes reproduces, and whose zero past the end planes is the
// ellipsoid's pole.

#include <optional>
#include <vector>

#include "segmentation/ellipse_fit_sections.hpp"

namespace pinhole::processing::segmentation {

// The not-a-knot cubic spline through (i, values[i]), i = 0..n-1 (n >= 1):
// one cubic through four points, the parabola through three, the line
// through two, the constant of one. Outside [0, n-1] its end pieces go on.
class CubicSpline {
 public:
  explicit CubicSpline(std::vector<double> values);
  double operator()(double t) const;

 private:
  std::vector<double> y_;
  std::vector<double> m_;  // second derivatives at the knots
};

class SectionSpline {
 public:
  // sections: one per plane, as fit_sections() gives them; the planes with an
  // ellipse must be consecutive (they are for a connected object). Throws
  // std::invalid_argument when none has one or they have gaps.
  explicit SectionSpline(const std::vector<std::optional<SectionEllipse>>& sections);

  // The ellipse at position t along the axis, in plane indices. Between the
  // first and the last plane with a section: the splines. Beyond them, for up
  // to one plane: the splines' end pieces for as long as the ellipse stays
  // one and keeps shrinking (an ellipsoid's cap); if it does not shrink from
  // the end plane on (a flat end), the end plane's ellipse for half a plane,
  // as without the spline. Elsewhere none.
  std::optional<SectionEllipse> at(double t) const;

 private:
  struct EndCap {
    bool hold = true;     // the end plane's ellipse, not the end piece
    double extent = 0.5;  // planes beyond the end plane
  };
  SectionEllipse evaluate(double t) const;
  EndCap end_cap(bool below) const;
  int first_ = 0, last_ = 0;
  SectionEllipse first_section_, last_section_;
  EndCap below_, above_;
  std::vector<CubicSpline> splines_;  // cu, cv, suu, suv, svv over planes first_..last_
};

}  // namespace pinhole::processing::segmentation
