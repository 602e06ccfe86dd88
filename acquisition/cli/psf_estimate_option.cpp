// --blur-sigma-um estimate, and what `pinhole psf` prints: the PSF read from
// the stack's own boundaries.
#include "psf_estimate_option.hpp"

#include "measure_args.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace pinhole::cli {

processing::PsfEstimate read_stack_psf(acquisition::StackReader& reader, int channel,
                                       const std::array<double, 3>& voxel_um) {
  const acquisition::StackInfo& info = reader.info();
  std::vector<drivers::Frame> planes;
  std::vector<processing::SliceView> views;
  std::vector<double> z_um;
  planes.reserve(std::size_t(info.size_z));
  for (int z = 0; z < info.size_z; ++z) {
    planes.push_back(reader.read_plane(channel, z));
    // The same z as the measurement: the file's per-plane position when it has one.
    z_um.push_back(info.plane_position_z_um(channel, z).value_or(z * voxel_um[2]));
  }
  for (const drivers::Frame& p : planes) views.push_back(plane_view(p));
  const processing::Grid grid{static_cast<int>(info.size_x), static_cast<int>(info.size_y),
                              info.size_z, voxel_um[0], voxel_um[1]};
  return processing::estimate_psf(grid, views, z_um);
}

processing::PsfEstimate estimate_stack_psf(acquisition::StackReader& reader, int channel,
                                           const std::array<double, 3>& voxel_um) {
  processing::PsfEstimate e = read_stack_psf(reader, channel, voxel_um);
  if (!e.estimable) {
    throw BadInput(reader.info().path.string() + ": the PSF cannot be estimated from the data: " +
                   e.reason + "; pass --blur-sigma-um X,Y,Z");
  }
  return e;
}

namespace {

// A value and its uncertainty to the uncertainty's first significant digit
// (two when that digit is 1 or 2).
std::string with_error(double value, double error) {
  int digits = 3;
  if (error > 0 && std::isfinite(error)) {
    const double lead = error / std::pow(10.0, std::floor(std::log10(error)));
    digits = std::clamp(-int(std::floor(std::log10(error))) + (lead < 3 ? 1 : 0), 0, 6);
  }
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f +- %.*f", digits, value, digits, error);
  return buffer;
}

}  // namespace

std::string describe_psf(const processing::PsfEstimate& e) {
  std::string out = "sigma_xy " + with_error(e.sigma_xy_um, e.sigma_xy_se_um) + " um, sigma_z " +
                    with_error(e.sigma_z_um, e.sigma_z_se_um) + " um (" +
                    std::to_string(e.lateral_profiles) + " lateral, " +
                    std::to_string(e.axial_profiles) + " axial boundary profiles)";
  if (!e.note.empty()) out += "; " + e.note;
  return out;
}

nlohmann::json psf_json(const processing::PsfEstimate& e) {
  nlohmann::json j{{"estimable", e.estimable}};
  if (!e.estimable) {
    j["reason"] = e.reason;
    return j;
  }
  j["sigma_xy_um"] = e.sigma_xy_um;
  j["sigma_z_um"] = e.sigma_z_um;
  j["sigma_xy_se_um"] = e.sigma_xy_se_um;
  j["sigma_z_se_um"] = e.sigma_z_se_um;
  j["blur_sigma_um"] = e.blur_sigma_um();
  j["lateral_profiles"] = e.lateral_profiles;
  j["axial_profiles"] = e.axial_profiles;
  j["background"] = e.background;
  j["contrast"] = e.contrast;
  j["note"] = e.note.empty() ? nlohmann::json(nullptr) : nlohmann::json(e.note);
  return j;
}

}  // namespace pinhole::cli
