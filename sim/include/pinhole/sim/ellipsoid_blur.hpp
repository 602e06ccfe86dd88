#pragma once
// The PSF-blurred indicator of a solid ellipsoid: at point p, the fraction of a
// Gaussian PSF centred on p that lies inside the ellipsoid (which is exactly the
// convolution of the indicator with the PSF, since the Gaussian is symmetric).
//
// Method. Scaling z by sigma_lateral / sigma_axial makes the PSF isotropic and
// keeps the ellipsoid an ellipsoid, so only isotropic blur needs solving:
//  * surface mode (object large against the PSF, sigma * max curvature < 0.25):
//    the blurred indicator near the surface is that of the sphere whose radius is
//    the local mean-curvature radius 1/H at the nearest surface point, evaluated
//    at the point's signed distance - the closed form for a blurred ball. It is
//    exact for spheres and carries the mean-curvature shift (delta = sigma^2 H) of
//    the half-maximum surface for every convex shape.
//    Unequal principal curvatures add a second-order correction: the difference
//    between the blurred paraboloids with curvatures (k1, k2) and (H, H).
//  * exact mode (small or strongly curved objects, e.g. sub-resolution beads): in
//    the principal frame the isotropic Gaussian is separable; the chord along the
//    shortest axis integrates to two erfs and the other two offsets are integrated
//    numerically over the silhouette (Gauss-Legendre with sine substitutions).
// Far from the surface (6 sigma) the value is 0 or 1 without further work.

#include "pinhole/sim/geometry.hpp"
#include "pinhole/sim/optics.hpp"

namespace pinhole::sim {

struct QuadratureRule;

// Closed form: probability that a 3-D isotropic Gaussian (sigma) centred at
// distance r from the centre of a ball of radius R falls inside the ball.
double blurred_ball(double r_um, double radius_um, double sigma_um);

class BlurredEllipsoid {
 public:
  // rotation's columns are the semi-axes' directions; all in true sample coordinates.
  BlurredEllipsoid(const Vec3& centre_um, const Mat3& rotation, const Vec3& semi_axes_um,
                   const PsfSigmas& psf);

  // Blurred indicator at p (true coordinates), 0..1. `scale` evaluates the
  // ellipsoid scaled about its centre by that factor (irregular surfaces use it).
  double value(const Vec3& p_um, double scale = 1.0) const;

  const Vec3& centre_um() const { return centre_; }
  // Half-size of the box around the centre outside which value() < 1e-9 (scale 1).
  const Vec3& reach_um() const { return reach_; }
  bool uses_exact_integration() const { return exact_; }

 private:
  double surface_value(const Vec3& local, double sigma) const;
  double exact_value(const Vec3& local, double sigma) const;

  Vec3 centre_;
  Vec3 reach_;
  double z_scale_;   // transformed z = true z * z_scale_
  Vec3 centre_t_;    // centre in transformed coordinates
  Mat3 frame_t_;     // columns: principal axes in transformed coordinates
  Vec3 axes_t_;      // semi-axes in transformed coordinates, descending
  double sigma_t_;   // isotropic PSF sigma in transformed coordinates
  bool exact_ = false;
  const struct QuadratureRule* rule_;
};

}  // namespace pinhole::sim
