#pragma once

// The least-squares fit of all boundary profiles at once: parameters sx, sz
// (the blur), B, C (background and contrast), d0 (a common offset of the
// crossings, which should come out near 0) and the profile's excess kurtosis
// along lateral and axial normals. Sample k of profile l at t along its line
// is modelled as
//   B + C F(c, v),   c = surface - d,
//   d       = n_e t + 1/2 t^2 t_e^T K t_e          (distance from the tangent plane)
//   surface = (L - B - C/2) / |grad s| + shift(Sigma + S) + d0,
//   v       = 2 t line_cross + t^2 line_square + locate variance,
// F the curved blurred step of curved_edge.hpp at depth c under the blur
// Sigma with v more variance (and the kurtosis as a first-order Edgeworth
// term): the first term of `surface` moves the crossing of the level L to
// the smoothed data's half-maximum, the shift (S the smoothing's variance)
// from there to the surface. Where the samples clip, the model is the
// censored mean. Levenberg-Marquardt from a coarse search of sx over the
// lateral profiles and sz over the axial ones; the kurtoses pulled towards 0
// with the weight of a prior of sd 0.5 against the residuals (a
// pixel-integrated or sampled kernel is read as its standard deviation; on
// noisy data the kurtosis cannot trade against the width); standard errors
// from the cluster-robust sandwich (clusters: the profiles' blocks).

#include <string>

#include "psf/edge_profiles.hpp"

namespace pinhole::processing::psf {

struct FitSettings {
  double level = 0;                     // L, where the crossings were taken
  Vec3 smoothing_variance_um2{};        // S
  double background = 0, contrast = 0;  // the start
  double min_sigma_um = 0.005, max_sigma_um = 5.0;
  // Samples clip at `top` (0: never). A clipped sample holds on average
  // E[min(X, top)], X ~ N(mean, var(mean)), the variance linear in the mean
  // between these two (shot noise): so clipped plateaus keep their samples.
  double top = 0;
  double background_variance = 0, plateau_variance = 0;
};

struct EdgeFit {
  bool ok = false;
  std::string failure;  // when not ok
  double sx = 0, sz = 0, background = 0, contrast = 0, offset_um = 0;
  double sx_se = 0, sz_se = 0;
  double rms = 0;
  std::size_t samples = 0;
};

EdgeFit fit_edges(const Profiles& profiles, const FitSettings& settings);

}  // namespace pinhole::processing::psf
