#pragma once

// Where the iso-surface of objects that clip lies (docs/measurement.md,
// "Clipped objects"). Across an edge of normal n the raw data are
// B + C Phi(-x / sigma_p), x the distance outward from the true edge and
// sigma_p^2 = n^T Sigma_psf n, recorded as min(X, top) under shot noise; the
// prefilter then blurs them by sigma_q^2 = n^T Sigma_prefilter n. The
// smoothed profile is s(x) = E[min(X(x - y), top)] averaged over y ~
// N(0, sigma_q^2); the iso-surface at level L lies at x_L, s(x_L) = L, where
// an unclipped stack's half-maximum surface lies at 0. So each element of the
// surface is moved inward along its normal by x_L(n): the volume by
// -x_L A + x_L^2 M (M = the integral of H), the area by -x_L 2M + x_L^2 K
// (the parallel surface; K the integral of the Gaussian curvature, taken as
// an umbilic tile's M^2 / A), and the blur correction, computed on the
// iso-surface, is scaled to the smaller surface it is meant for.
//
// The level is where s is steepest (its inflection, for the mean normal):
// the least noise in the surface, and where linear interpolation between
// samples puts a vertex where the smooth profile crosses.

#include <array>
#include <utility>
#include <vector>

namespace pinhole::processing::mc {

struct ClipProfile {
  double background = 0, contrast = 0, top = 255;
  double background_variance = 0, gain = 0;    // the raw variance: v_B + g (mean - B)
  std::array<double, 3> psf_variance{};        // um^2, x y z
  std::array<double, 3> prefilter_variance{};  // um^2, x y z (0: none)
};

class ClipOffset {
 public:
  explicit ClipOffset(const ClipProfile& p);

  double level() const { return level_; }
  // The contrast of a Gaussian step with the smoothed profile's slope at the
  // level, for the mean normal (what the noise-roughness term asks for).
  double slope_contrast() const { return slope_contrast_; }
  // x_L for a surface element whose normal has n_z^2 = w.
  double offset_um(double w) const;

  // The (volume, area) moves of a tile of area A, normal spread nn_z
  // (sum A n_z^2), integral of 2H mean_curvature; and the factor that scales
  // its blur correction's volume term.
  struct Move {
    double volume = 0, area = 0, blur_scale = 1;
  };
  Move move(double area, double nn_z, double mean_curvature) const;

  // The smoothed profile at x (um) for sigma_p^2, sigma_q^2 (um^2).
  double smoothed(double x, double psf_variance, double prefilter_variance) const;

 private:
  std::pair<double, double> variances(double w) const;
  double crossing(double level, double w) const;

  ClipProfile p_;
  double level_ = 0, slope_contrast_ = 0;
  std::vector<double> table_;  // x_L at w = i / (size - 1)
};

}  // namespace pinhole::processing::mc
