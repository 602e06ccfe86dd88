#include "reproduce_plan.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

namespace pinhole::reproduce {

namespace {

namespace fs = std::filesystem;

// The report's grid: 0.1946 um pixels, 70 slices 0.2622 um apart (18.354 um).
constexpr double kPixelUm = 0.1946;
constexpr double kStepUm = 0.2622;
constexpr double kDepthUm = 70 * kStepUm;
// config/specimens/bead.yaml: the 15 um bead at (49.8, 49.8, 9.2) um.
constexpr double kBeadCentreUm = 49.8;
constexpr double kBeadRadiusUm = 7.5;
// PMT voltages: the bright set's interior clips at 255 as a high voltage
// does (about 470 grey levels of signal), the dim set's sits near 240.
constexpr double kBrightVolts = 780;
constexpr double kDimVolts = 700;

// An ROI around the bead with `margin_um` of background on each side.
drivers::Roi bead_roi(double pixel_um, double margin_um) {
  const double half = kBeadRadiusUm + margin_um;
  const auto first = static_cast<std::uint32_t>(std::floor((kBeadCentreUm - half) / pixel_um));
  const auto last = static_cast<std::uint32_t>(std::ceil((kBeadCentreUm + half) / pixel_um));
  return {first, first, last - first + 1, last - first + 1};
}

DataSetSpec bead_set(std::string name, std::string description, double volts, const Paths& paths,
                     bool quick) {
  DataSetSpec s;
  s.name = std::move(name);
  s.description = std::move(description);
  s.specimen = paths.config / "specimens" / "bead.yaml";
  s.pixel_um = kPixelUm;
  s.step_um = kStepUm;
  s.slices = 70;
  // The report's whole 512 x 512 field; --quick an ROI with 3 um around the bead.
  s.roi = quick ? bead_roi(kPixelUm, 3.0) : drivers::Roi{0, 0, 512, 512};
  s.gain_v = volts;
  return s;
}

fs::path write_orientation_specimen(const ReproducePlan& plan, const Paths& paths) {
  std::string text =
      "# Ellipsoids of one shape at several orientations, for the dividing cubes'\n"
      "# area against orientation (written by pinhole reproduce).\n"
      "name: orientations\n"
      "description: CMFDA ellipsoids, one per orientation\n"
      "bleaching: {CMFDA: 0.0004}\n"
      "objects:\n";
  const auto& a = plan.ellipsoid_semi_axes_um;
  for (std::size_t i = 0; i < plan.orientation_list.size(); ++i) {
    const Orientation& o = plan.orientation_list[i];
    const double x = 6.0 + 11.0 * static_cast<double>(i % 3),
                 y = 6.0 + 11.0 * static_cast<double>(i / 3);
    text += fmt::format(
        "  - {{type: ellipsoid, name: {}, centre_um: [{}, {}, 5.0], semi_axes_um: [{}, {}, {}],\n"
        "     orientation_deg: [{}, {}, {}], dyes: [CMFDA]}}\n",
        o.name, x, y, a[0], a[1], a[2], o.degrees[0], o.degrees[1], o.degrees[2]);
  }
  const fs::path path = paths.out / "inputs" / "specimens" / "orientations.yaml";
  fs::create_directories(path.parent_path());
  std::ofstream out(path);
  out << text;
  if (!out.flush()) throw std::runtime_error(path.string() + ": cannot write");
  return path;
}

}  // namespace

ReproducePlan make_plan(bool quick, const Paths& paths) {
  ReproducePlan p;
  p.quick = quick;
  p.bright = bead_set("bright-70", "the bright data set: 70 slices, PMT at 780 V (Tables 1-3)",
                      kBrightVolts, paths, quick);
  p.dim = bead_set("dim-70", "the dim data set: 70 slices, PMT at 700 V (Tables 4-5)", kDimVolts,
                   paths, quick);
  // The dual-pass scan at the dim set's voltage, where the live default pipeline's level holds (its
  // auto iso reads a plateau that is mostly unclipped).
  p.live = bead_set("dim-140-live", "the dim set as a dual-pass scan, 2 x 70 slices, measured live",
                    kDimVolts, paths, true);
  p.live.step_um = kStepUm / 2;
  p.live.slices = 140;
  p.live.passes = 2;
  p.live.live = true;

  // The bead at coarser and finer voxels, the report's shape (z step 1.347 x
  // the pixel) over the report's depth, photon-limited but unclipped.
  const std::vector<double> pixels =
      quick ? std::vector<double>{0.6, 0.3, kPixelUm}
            : std::vector<double>{0.8, 0.6, 0.45, 0.3, kPixelUm, 0.13, 0.1};
  for (double px : pixels) {
    DataSetSpec s = bead_set(fmt::format("bead-{:.4g}um", px),
                             fmt::format("the bead at {:.4g} um pixels", px), 650, paths, true);
    s.pixel_um = px;
    s.step_um = px * kStepUm / kPixelUm;
    s.slices = static_cast<int>(std::ceil(kDepthUm / s.step_um)) + 1;
    s.roi = bead_roi(px, 3.0);
    s.field_px = {s.roi.x + s.roi.width + 1, s.roi.y + s.roi.height + 1};
    p.voxel_sizes.push_back(s);
  }

  p.ellipsoid_semi_axes_um = {4.0, 3.0, 2.0};
  p.orientation_list = {{"axes-xyz", "axes along x, y, z", {0, 0, 0}},
                        {"pitch-45", "pitch 45 deg", {0, 45, 0}},
                        {"diagonal", "long axis along (1,1,1)", {45, 35.26, 0}}};
  if (!quick) {
    p.orientation_list.insert(
        p.orientation_list.begin() + 1,
        {{"yaw-30", "yaw 30 deg", {30, 0, 0}}, {"pitch-20", "pitch 20 deg", {0, 20, 0}}});
    p.orientation_list.push_back({"roll-60-pitch-30", "roll 60, pitch 30 deg", {0, 30, 60}});
  }
  DataSetSpec& e = p.orientations;
  e.name = "orientations";
  e.description = "ellipsoids 4 x 3 x 2 um at several orientations, 300 photons (little noise)";
  e.specimen = write_orientation_specimen(p, paths);
  e.pixel_um = kPixelUm;
  e.step_um = kStepUm;
  e.slices = 40;
  e.roi = {0, 0, 200, p.orientation_list.size() > 3 ? 140u : 84u};
  e.gain_v = 480;
  e.laser_power_pct = 30;
  e.pixel_dwell_us = 8;

  p.dividing_levels = quick ? std::vector<int>{0, 1, 2, 3} : std::vector<int>{0, 1, 2, 3, 4, 5};
  for (double iso = 100; iso <= 250; iso += quick ? 25 : 10) p.sweep_levels.push_back(iso);
  return p;
}

}  // namespace pinhole::reproduce
