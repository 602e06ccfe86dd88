#pragma once

// What the blur-bias correction may do to one closed surface
// (docs/measurement.md, "Limits of the correction"). A body resolved by the
// blur (a union of balls of radius reach) contains, around each of its
// surface points, a ball whose centre the blur keeps at or above half the
// contrast: its surface lies within reach outside the iso-surface, and by the
// same argument for the background, within reach inside it. The corrected
// volume and area are held to those of the iso-surface's parallel bodies.
// A surface thinner on average (3 V / A, a ball's radius) than twice the
// widest sigma is noise or an object the blur barely resolves, where the
// correction's expansion in sigma / R does not converge: it is below
// resolution and not corrected.

#include <array>

namespace pinhole::processing::mc {

class CorrectionLimits {
 public:
  struct Range {
    double lo = 0, hi = 0;
  };

  // variance: the blur covariance's diagonal (um^2), the widest z smoothing
  // of the stack included.
  explicit CorrectionLimits(const std::array<double, 3>& variance);

  // rho_0 = (median of chi with 3 degrees of freedom) sigma_max.
  double reach_um() const { return reach_; }
  // 2 sigma_max: the least mean thickness the correction is applied to.
  double least_thickness_um() const { return least_thickness_; }

  // A closed iso-surface (an object's outer shell, or a cavity's as a body):
  // what it encloses (> 0), its area and its bounding box's edges.
  struct Surface {
    double volume_um3 = 0, area_um2 = 0;
    std::array<double, 3> extent_um{};
  };
  bool below_resolution(const Surface& s) const {
    return !(s.volume_um3 > 0 && 3 * s.volume_um3 >= least_thickness_ * s.area_um2);
  }
  // Bounds of the true volume and area of the body a resolved surface encloses.
  Range volume(const Surface& s) const;
  Range area(const Surface& s) const;

  // A shell's corrected volume, signed like its iso-surface's (a cavity's is
  // negative), held to what the body it encloses allows: its uncorrected
  // volume when that body is below resolution.
  double held_volume(double volume_um3, const Surface& body, double corrected_um3) const;

 private:
  double reach_ = 0, least_thickness_ = 0;
};

}  // namespace pinhole::processing::mc
