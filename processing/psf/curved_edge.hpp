#pragma once

// The profile across a curved boundary under a Gaussian blur, as the PSF fit
// models it: a Gaussian-blurred step, shifted and widened by the curvature
// to second order.
//
// Near a surface point, u along the outward normal n and x tangential, the
// object is u < -1/2 x^T K x (K the shape operator, convex > 0). The blurred
// indicator at u n is P(eps_n + Y < -u), eps ~ N(0, Sigma), Y = 1/2
// eps_t^T K eps_t. With eps_t = a eps_n + eta (a = P Sigma n / sigma_n^2,
// eta ~ N(0, C_t) independent of eps_n, C_t the tangential covariance given
// the normal component), expanding in Y to second order gives the planar
// profile Phi(-u / sigma_n) plus terms even in u (a shift of the half-maximum
// inward, 1/2 tr(K C_t) + 1/4 a^T K a sigma_n^2) and odd in u. The odd terms
// are projected, as a least-squares fit of a Gaussian-blurred step would
// weigh them, on a change of its variance:
//   tau = 1/2 tr((K C_t)^2) - 1/2 beta sigma_n^2 - 1/2 alpha T sigma_n^2
//         - 5/8 alpha^2 sigma_n^4,
// alpha = a^T K a, beta = (K a)^T C_t (K a), T = tr(K C_t). For a ball at its
// equator under the confocal PSF (a = 0) tau / sigma_n^2 = (sx^4 + sz^4) /
// (2 sx^2 R^2): 8 % of the variance at R = 2 um, 0.7 % at 7 um.
// tests/unit/processing/psf_estimate_test.cpp checks shift and width against
// a numerically blurred ball.
//
// A grid line along axis e is not the normal: its sample at t from the
// crossing lies at distance n_e t + 1/2 t^2 t_e^T K t_e from the tangent
// plane (t_e = e - n_e n), and the tangential blur there is seen through the
// slope of the surface: the variance grows by 2 t t_e^T K P Sigma n + t^2
// (K t_e)^T P Sigma P (K t_e).

#include "psf/smoothed_stack.hpp"

namespace pinhole::processing::psf {

struct CurvedEdge {
  double normal_variance = 0;  // sigma_n^2
  double shift = 0;            // the half-maximum lies this far inside the surface (um)
  double variance = 0;         // of the Gaussian-blurred step that fits the profile (um^2)
  double line_cross = 0;       // variance += 2 t line_cross + t^2 line_square, t along the line
  double line_square = 0;
};

// n the outward unit normal, k the shape operator, blur = diag(Sigma) (um^2),
// axis the line's.
CurvedEdge curved_edge(const Vec3& n, const Mat3& k, const Vec3& blur, int axis);

// t_e^T K t_e: the curvature of the surface along the line's tangential part.
double line_curvature(const Vec3& n, const Mat3& k, int axis);

}  // namespace pinhole::processing::psf
