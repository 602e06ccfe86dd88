// estimate_psf(): the level and noise from the iso estimate, the smoothed
// stack, the boundary profiles, the fit, and the verdict (psf_estimate.hpp).
#include "pinhole/processing/psf_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "pinhole/processing/estimate_iso.hpp"
#include "psf/edge_fit.hpp"
#include "psf/edge_profiles.hpp"
#include "psf/smoothed_stack.hpp"

namespace pinhole::processing {

namespace {

PsfEstimate refused(std::string reason) {
  PsfEstimate e;
  e.reason = std::move(reason);
  return e;
}

std::string um(double v) {
  std::ostringstream os;
  os << std::setprecision(3) << v;
  return os.str();
}

}  // namespace

PsfEstimate estimate_psf(const Grid& grid, std::span<const SliceView> slices,
                         std::span<const double> z_um, const PsfEstimateSettings& settings) {
  const psf::RawStack raw(grid, slices, z_um);
  if (raw.depth() < 5)
    return refused("a stack of " + std::to_string(raw.depth()) + " slices (at least 5)");
  const IsoEstimate iso = estimate_iso(slices);
  if (!iso.valid) return refused("no boundaries to read: " + iso.note);
  const double background = iso.background_mean, contrast = iso.plateau_mean - iso.background_mean;
  if (!(contrast > 0))
    return refused("no boundaries to read: the plateau is not above the background");
  // Shot noise: the variance is linear in the mean, so at the half-maximum it
  // is half-way between the background's and the plateau's.
  const double noise_variance = 0.5 * (iso.background_variance + iso.plateau_variance);

  const double mean_dz = (raw.z_um().back() - raw.z_um().front()) / (raw.depth() - 1);
  const psf::Vec3 sigma{std::max(settings.locate_sigma_xy_um, 1.2 * grid.pixel_x_um),
                        std::max(settings.locate_sigma_xy_um, 1.2 * grid.pixel_y_um),
                        std::max(settings.locate_sigma_z_um, 1.2 * mean_dz)};
  const psf::SmoothedStack smoothed(raw, sigma);

  psf::ProfileSettings ps;
  ps.level = background + 0.5 * contrast;
  ps.contrast = contrast;
  ps.min_normal_cosine = std::cos(settings.max_tilt_deg * std::numbers::pi / 180);
  ps.noise_variance = noise_variance;
  ps.max_profiles = settings.max_profiles;
  const psf::Profiles profiles = psf::collect_profiles(raw, smoothed, ps);

  PsfEstimate e;
  e.lateral_profiles = profiles.lateral;
  e.axial_profiles = profiles.axial;
  if (profiles.lateral < settings.min_profiles || profiles.axial < settings.min_profiles) {
    e.reason =
        "too few boundary profiles: " + std::to_string(profiles.lateral) +
        " with normals near the xy plane, " + std::to_string(profiles.axial) +
        " near z (at least " + std::to_string(settings.min_profiles) +
        " of each; objects whose boundaries lie inside the stack, a few um across, are needed)";
    return e;
  }

  psf::FitSettings fs;
  fs.level = ps.level;
  fs.smoothing_variance_um2 = smoothed.kernel_variance_um2();
  fs.background = background;
  fs.contrast = contrast;
  fs.top = raw.top();
  fs.background_variance = iso.background_variance;
  fs.plateau_variance = iso.plateau_variance;
  const psf::EdgeFit fit = psf::fit_edges(profiles, fs);
  e.background = fit.background;
  e.contrast = fit.contrast;
  e.rms_residual = fit.rms;
  if (!fit.ok) {
    e.reason = "the edge fit failed: " + fit.failure;
    return e;
  }
  e.sigma_xy_um = fit.sx;
  e.sigma_z_um = fit.sz;
  e.sigma_xy_se_um = fit.sx_se;
  e.sigma_z_se_um = fit.sz_se;
  // A blur the boundaries cannot pin down is no estimate.
  constexpr double kWorstRelativeError = 0.25;
  if (!(fit.sx_se < kWorstRelativeError * fit.sx) || !(fit.sz_se < kWorstRelativeError * fit.sz)) {
    e.reason = "ill-conditioned: sigma_xy " + um(fit.sx) + " +- " + um(fit.sx_se) +
               " um, sigma_z " + um(fit.sz) + " +- " + um(fit.sz_se) +
               " um (more or larger objects, or less noise, are needed)";
    return e;
  }
  e.estimable = true;
  if (profiles.clipped > 0) {
    const double share = double(profiles.clipped) / double(profiles.value.size());
    if (share > 0.01) {
      e.note =
          std::to_string(int(std::lround(100 * share))) +
          " % of the profile samples are clipped at the top of the range (modelled as censored "
          "shot noise; less gain would be safer)";
    }
  }
  return e;
}

std::ostream& operator<<(std::ostream& os, const PsfEstimate& e) {
  if (!e.estimable) return os << "PSF not estimable: " << e.reason;
  os << "sigma_xy " << um(e.sigma_xy_um) << " +- " << um(e.sigma_xy_se_um) << " um, sigma_z "
     << um(e.sigma_z_um) << " +- " << um(e.sigma_z_se_um) << " um (" << e.lateral_profiles
     << " lateral, " << e.axial_profiles << " axial profiles)";
  if (!e.note.empty()) os << "; " << e.note;
  return os;
}

}  // namespace pinhole::processing
