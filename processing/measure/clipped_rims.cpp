#include "measure/clipped_rims.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <vector>

#include "psf/edge_profiles.hpp"
#include "psf/smoothed_stack.hpp"
#include "threshold/censored_step_fit.hpp"

namespace pinhole::processing::mc {

namespace {

// The profiles are located on the data smoothed by about the PSF estimate's
// kernel (psf_estimate.hpp), at least 1.2 voxels along each axis.
constexpr double kLocateXyUm = 0.25, kLocateZUm = 0.35;
constexpr double kMaxTiltDeg = 35.0;
constexpr int kMaxProfiles = 20000;

}  // namespace

ClippedRims read_clipped_rims(const Grid& grid, std::span<const SliceView> slices,
                              std::span<const double> z_um, const IsoEstimate& e,
                              const std::array<double, 3>& psf_variance,
                              const std::array<double, 3>& prefilter_variance) {
  ClippedRims out;
  if (slices.size() < 5 || grid.width < 5 || grid.height < 5) {
    out.note = e.note + " (a stack too small to read the rims below the clip)";
    return out;
  }
  Grid g = grid;
  g.depth = int(slices.size());
  const psf::RawStack raw(g, slices, z_um);
  const double top = raw.top(), b = e.background_mean;
  // Shot noise through the origin, the background's variance per grey level:
  // the fit's start (a detector offset or read noise, or a dark background,
  // make it no more), which it then reads from the rims' residuals.
  const double gain = e.background_variance / std::max(b, 0.5);
  const double mean_dz = (z_um.back() - z_um.front()) / double(slices.size() - 1);
  const psf::Vec3 sigma{std::max(kLocateXyUm, 1.2 * g.pixel_x_um),
                        std::max(kLocateXyUm, 1.2 * g.pixel_y_um),
                        std::max(kLocateZUm, 1.2 * mean_dz)};
  const psf::SmoothedStack smoothed(raw, sigma);
  psf::ProfileSettings ps;
  ps.level = b + 0.5 * (top - b);
  ps.contrast = top - b;
  ps.min_normal_cosine = std::cos(kMaxTiltDeg * std::numbers::pi / 180);
  ps.noise_variance = e.background_variance + gain * (ps.level - b);
  ps.max_profiles = kMaxProfiles;
  const psf::Profiles profiles = psf::collect_profiles(raw, smoothed, ps);

  // The axial profiles only: a lateral edge is a pixel or two wide, and a
  // detector that integrates over its pixels makes its profile flatter
  // topped than a Gaussian of the same variance (the contrast read from
  // lateral rims came out 10-20 % low where most of the step clips). Each
  // profile from its crossing, its distance from the tangent plane with the
  // line's bend (the level set's curvature), the crossing's scatter
  // averaged over; its edge a multiple of its smoothed width away.
  const psf::Vec3& locate = smoothed.kernel_variance_um2();
  std::vector<threshold::CensoredProfile> rims;
  rims.reserve(profiles.edges.size());
  for (const psf::EdgeProfile& edge : profiles.edges) {
    if (edge.axis != 2) continue;
    threshold::CensoredProfile p;
    double v = 0, w = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      v += edge.normal[i] * edge.normal[i] * psf_variance[i];
      w += edge.normal[i] * edge.normal[i] * locate[i];
    }
    p.sigma_um = std::sqrt(v);
    p.scatter_variance_um2 = edge.locate_variance_um2;
    p.position_scale_um = std::sqrt(v + w);
    const std::size_t a = std::size_t(edge.axis);
    const double along = edge.normal[a];
    // The line's direction in the tangent plane, and the bend along it.
    psf::Vec3 t{};
    for (std::size_t i = 0; i < 3; ++i) t[i] = (i == a ? 1.0 : 0.0) - along * edge.normal[i];
    double bend = 0;
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 3; ++j) bend += t[i] * edge.shape[i][j] * t[j];
    for (std::size_t k = edge.first; k < edge.first + edge.count; ++k) {
      const double o = profiles.offset_um[k];
      p.distance_um.push_back(along * o + 0.5 * o * o * bend);
      p.value.push_back(profiles.value[k]);
    }
    rims.push_back(std::move(p));
  }
  threshold::CensoredFitSettings fs;
  fs.background = b;
  fs.top = top;
  fs.background_variance = e.background_variance;
  fs.gain = gain;
  fs.estimate_gain = true;
  const threshold::CensoredFit fit = threshold::fit_censored_steps(rims, fs);
  if (!fit.ok) {
    out.note = e.note + " (the rims below the clip could not be read: " + fit.failure + ")";
    return out;
  }
  // A contrast the clip could not hide (below the range), or one no rim
  // bears out, is no reading: the level stays the interior's.
  if (!(fit.contrast > 0.9 * (top - b) && fit.contrast < 20 * (top - b))) {
    std::ostringstream os;
    os << e.note << " (the rims below the clip read a contrast of " << fit.contrast
       << " over a range of " << top - b << ", not taken)";
    out.note = os.str();
    return out;
  }
  ClipProfile cp;
  cp.background = b;
  cp.contrast = fit.contrast;
  cp.top = top;
  cp.background_variance = e.background_variance;
  cp.gain = fit.gain;
  cp.psf_variance = psf_variance;
  cp.prefilter_variance = prefilter_variance;
  out.offset.emplace(cp);
  if (!(out.offset->level() > b && out.offset->level() < top)) {
    out.offset.reset();
    out.note = e.note + " (the level the rims below the clip give lies outside the data)";
    return out;
  }
  out.contrast = fit.contrast;
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << "objects clip: level read from the rim (contrast "
     << fit.contrast << " from " << fit.profiles << " rim profiles, level " << out.offset->level()
     << ")";
  out.note = os.str();
  return out;
}

}  // namespace pinhole::processing::mc
