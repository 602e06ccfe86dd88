#pragma once

// The profile across a curved boundary under a Gaussian blur, as the PSF fit
// models it.
//
// Near a surface point, u along the outward normal n and x tangential, the
// object is u < -1/2 x^T K x (K the shape operator, convex > 0). The blurred
// indicator at depth c inside the surface (c = -u) is P(Z < c),
//   Z = X + 1/2 eps_t^T K eps_t,  X = eps_n ~ N(0, sigma_n^2),
// eps ~ N(0, Sigma). With eps_t = a X + eta (a = P Sigma n / sigma_n^2, eta ~
// N(0, C_t) independent of X, C_t the tangential covariance given the normal
// component) and eta = L xi, xi ~ N(0, I_2), L = C_t^(1/2) R with R turning
// C_t^(1/2) K C_t^(1/2) to diag(l1, l2), |l1| >= |l2|:
//   Z = X + 1/2 alpha X^2 + X (g1 xi1 + g2 xi2) + 1/2 (l1 xi1^2 + l2 xi2^2),
// alpha = a^T K a, g = L^T K a. Given xi1, the X terms are solved exactly:
// x* is the root of x (1 + g1 xi1) + 1/2 alpha x^2 = c - 1/2 (l1 xi1^2 + l2)
// and the xi2 terms, small, are taken as Gaussian (variance g2^2 x*^2 +
// l2^2 / 2 through the slope, their x-dependence as a scale 1 + g2^2):
//   P(Z < c | xi1) ~ Phi((1 + g2^2) x* / sqrt(sigma_n^2 + (g2^2 x*^2 + l2^2 / 2) / slope^2)),
// and xi1 is integrated by 8-point Gauss-Hermite when its terms matter (the
// dominant tangential blur is not small against the normal one: at a 2 um
// ball's equator under an axial blur 4.5 times the lateral the profile is
// 30 % wider in variance), else taken as Gaussian too. The half-maximum lies
// about (l1 + l2) / 2 = tr(K C_t) / 2 inside the surface (less where xi1's
// skew is large: the median of l1 xi1^2 / 2 is 0.45 of its mean).
// tests/unit/processing/psf/psf_estimate_test.cpp checks the profile against a
// numerically blurred ball.
//
// A grid line along axis e is not the normal: its sample at t from the
// crossing lies at distance n_e t + 1/2 t^2 t_e^T K t_e from the tangent
// plane (t_e = e - n_e n), and the tangential blur there is seen through the
// slope of the surface: the variance grows by 2 t t_e^T K P Sigma n + t^2
// (K t_e)^T P Sigma P (K t_e) (the caller's extra variance).

#include "psf/smoothed_stack.hpp"

namespace pinhole::processing::psf {

struct ProfilePoint {
  double f = 0;           // the profile (0 outside, 1 inside), Edgeworth term included
  double df_dc = 0;       // its derivative in the depth
  double df_dexcess = 0;  // and in the excess kurtosis
};

struct CurvedEdge {
  double normal_variance = 0;  // sigma_n^2
  double alpha = 0, l1 = 0, l2 = 0, g1 = 0, g2 = 0;
  bool quadrature = false;  // xi1 integrated, not taken as Gaussian
  double line_cross = 0;    // extra variance 2 t line_cross + t^2 line_square, t along the line
  double line_square = 0;
  // The half-maximum lies this far inside the surface (um): about
  // tr(K C_t) / 2, the profile's own root of 1/2.
  double shift() const;
  // The profile at depth c (um inside the surface), with extra variance
  // (um^2) and an excess kurtosis of the blur along the normal.
  ProfilePoint at_depth(double c, double extra_variance = 0, double excess = 0) const;
};

// n the outward unit normal, k the shape operator, blur = diag(Sigma) (um^2),
// axis the line's. quadrature: 1 or 0 to impose it (a fit keeps each line's
// choice while the blur moves, so that the model is smooth in it), -1 to
// choose (when xi1's terms reach 1 % of the variance).
CurvedEdge curved_edge(const Vec3& n, const Mat3& k, const Vec3& blur, int axis,
                       int quadrature = -1);

// t_e^T K t_e: the curvature of the surface along the line's tangential part.
double line_curvature(const Vec3& n, const Mat3& k, int axis);

}  // namespace pinhole::processing::psf
