#pragma once

// The blur of a z-stack estimated from its own object boundaries (the edge
// spread), for the measurer's blur-bias correction when nobody knows the PSF:
// MeasureSettings::blur_sigma_um = estimate.blur_sigma_um().
//
// Model: the data are background B plus contrast C times the objects blurred
// by a Gaussian of covariance diag(sx^2, sx^2, sz^2). Across a boundary of
// normal n the profile is B + C Phi(-d / sigma_n), d the distance along n,
// sigma_n^2 = n^T Sigma n. Grid lines (along x, y or z) that cross a boundary
// within a few tens of degrees of its normal give profiles of raw samples
// (no interpolation, so an edge a pixel wide is read as it was sampled);
// where each sample sits relative to the boundary comes from the data
// smoothed a little more (its half-maximum crossing, normal and curvature).
// One least-squares fit of all profiles gives sx, sz, B and C: profiles with
// normals near the xy plane carry sx, those near z carry sz. Curvature (the
// profile of a curved blurred surface is shifted and wider: 8 % of the
// lateral variance at a 2 um ball's equator under a confocal PSF), the
// smoothing's own shift of the crossing, the crossing's scatter from noise,
// the profile's kurtosis (a pixel-integrated kernel) and clipping are in the
// model, not left as bias. docs/measurement.md, "PSF from the data", has the
// method's summary and the accuracy.
//
// The estimate is the whole blur the data carry: the PSF plus whatever the
// sampling adds (a detector that integrates over its pixel adds h^2 / 12 per
// axis), which is what the blur correction wants.

#include <array>
#include <ostream>
#include <span>
#include <string>

#include "pinhole/processing/grid.hpp"
#include "pinhole/processing/slice.hpp"

namespace pinhole::processing {

struct PsfEstimateSettings {
  // A grid line is a profile of a boundary whose normal is within this angle
  // of the line (beyond it the line runs along the surface, and curvature
  // bends the profile more than the model's second order follows).
  double max_tilt_deg = 25.0;
  // Fewer profiles of either class (normals near the xy plane, near z) than
  // this: not estimable.
  int min_profiles = 40;
  // Standard deviations (um) of the smoothing that locates the boundaries;
  // each at least 1.2 voxels along its axis.
  double locate_sigma_xy_um = 0.25, locate_sigma_z_um = 0.35;
  // At most this many profiles enter the fit (every k-th of those found, in
  // grid order), which bounds the time on large stacks.
  int max_profiles = 60000;
};

struct PsfEstimate {
  bool estimable = false;
  std::string reason;  // why not, when not estimable
  // Gaussian standard deviations of the blur, um (z before any axial scale),
  // and their standard errors (cluster-robust over blocks of about 1 um of
  // surface, so neighbouring profiles' shared noise is counted).
  double sigma_xy_um = 0, sigma_z_um = 0;
  double sigma_xy_se_um = 0, sigma_z_se_um = 0;
  int lateral_profiles = 0, axial_profiles = 0;  // normals near the xy plane, near z
  double background = 0, contrast = 0;           // the fit's B and C (grey levels)
  double rms_residual = 0;                       // of the fit, grey levels
  std::string note;  // what to beware of (clipped samples, ...), else empty
  std::array<double, 3> blur_sigma_um() const { return {sigma_xy_um, sigma_xy_um, sigma_z_um}; }
};

// Slices in z order (8 or 16 bit, all grid.width x grid.height), z_um their
// positions (strictly increasing). Throws std::invalid_argument for input
// that is not a stack (sizes, bit depths, counts, z order); data without
// boundaries to read come back not estimable, with the reason.
// Memory: 4 bytes a voxel (the smoothed stack) and the profiles.
PsfEstimate estimate_psf(const Grid& grid, std::span<const SliceView> slices,
                         std::span<const double> z_um, const PsfEstimateSettings& settings = {});

std::ostream& operator<<(std::ostream& os, const PsfEstimate& estimate);

}  // namespace pinhole::processing
