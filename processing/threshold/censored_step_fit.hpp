#pragma once

// The true step contrast of objects whose interiors clip at the top of the
// range (docs/measurement.md, "Clipped objects"). Across an edge of known
// blur sigma_n the raw data are B + C Phi((D - d) / sigma_n), d the distance
// along the outward normal and D where the edge lies, recorded as
// min(X, top) with X ~ N(mean, v_B + g (mean - B)) (shot noise: the variance
// linear in the mean). The samples below the clip carry C: with sigma_n
// known, the shape of the profile's lower part says how high it would have
// risen. All profiles share C. Each profile's origin is where the smoothed
// data cross a level, which lies a fixed number of the profile's widths
// from the edge for a given class of normals (lateral, axial): D = k_group
// position_scale, one k per group, the crossing's scatter averaged over.
//
// Fit: least squares of all samples against the censored mean
// E[min(X, top)] (clipped samples stay in, so no selection on the noise),
// Levenberg-Marquardt over C and the k's from a coarse search of C; with
// estimate_gain, g from the residuals' variance (less the part the origin's
// scatter explains) against the mean, and the fit run again.

#include <cstddef>
#include <string>
#include <vector>

namespace pinhole::processing::threshold {

struct CensoredProfile {
  std::vector<double> distance_um;  // along the outward normal, from any origin
  std::vector<double> value;        // raw samples
  double sigma_um = 0;              // the blur along the normal
  // The variance (um^2) of the origin's scatter about where it should lie
  // (a crossing located on noisy data): averaged over, not taken as blur,
  // since the clip makes the two differ.
  double scatter_variance_um2 = 0;
  int group = 0;                 // its class of normals, 0 .. groups - 1
  double position_scale_um = 0;  // D = k_group position_scale_um
};

struct CensoredFitSettings {
  double background = 0;           // B
  double top = 255;                // the clip
  double background_variance = 0;  // v_B
  double gain = 0;                 // g: variance per grey level above B (the start)
  // Read g from the residuals too (their variance against the mean where
  // the samples neither clip nor sit in the background), refitting with it.
  bool estimate_gain = false;
  int groups = 1;
  int iterations = 60;  // per run of Levenberg-Marquardt (two runs)
};

struct CensoredFit {
  bool ok = false;
  std::string failure;
  double contrast = 0;
  double gain = 0;  // the g the fit ended with
  std::size_t profiles = 0, samples = 0, clipped = 0;
  std::vector<double> k;  // per group
  double rms = 0;         // of the residuals in standard deviations (1: the noise model holds)
};

// E[min(X, top)] for X ~ N(mean, variance) (photon counts never go below 0,
// so the background needs no floor); slope: d/d mean (the variance held).
double censored_mean(double mean, double variance, double top, double* slope = nullptr);

CensoredFit fit_censored_steps(const std::vector<CensoredProfile>& profiles,
                               const CensoredFitSettings& settings);

}  // namespace pinhole::processing::threshold
