#include "ellipse_fit_measure.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <span>

#include "bad_input.hpp"
#include "commands.hpp"
#include "pinhole/acquisition/report/report.hpp"
#include "pinhole/processing/ellipse_fit_measurer.hpp"

namespace pinhole::cli {

namespace {

// The options of the marching cubes that the ellipse fit has no use for.
constexpr const char* kMarchingCubesOnly[] = {
    "--vertices",    "--ambiguity", "--prefilter",   "--gaussian-sigma-um", "--blur-sigma-um",
    "--axial-scale", "--mesh",      "--mesh-object", "--auto-iso-stride",   "--threads", "--no-stack-settings"};
constexpr const char* kEllipseFitOnly[] = {"--combine", "--spline", "--supersample"};

double single_level(const std::string& text) {
  std::size_t used = 0;
  double level = 0;
  try {
    level = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  if (text.empty() || used != text.size() || !std::isfinite(level)) {
    throw BadInput(
        "--method ellipse-fit needs --iso LEVEL, one grey value (got '" + text +
        "'; the ellipse fit thresholds at a level given, it has no auto level or series)");
  }
  return level;
}

}  // namespace

void add_ellipse_fit_options(CLI::App& cmd, EllipseFitOptions& options) {
  cmd.add_option(
         "--combine", options.combine,
         "ellipse-fit: a cell is in when any direction's ellipse holds it (union) or all three do")
      ->check(CLI::IsMember({"union", "intersection"}))
      ->capture_default_str();
  cmd.add_flag("--spline", options.spline,
               "ellipse-fit: interpolate each direction's ellipses between planes (cubic splines)");
  cmd.add_option("--supersample", options.supersample,
                 "ellipse-fit: cumulative-space cells per voxel along each axis")
      ->check(CLI::Range(1, processing::kMaxEllipseFitSupersample))
      ->capture_default_str();
}

void check_ellipse_fit_options(const MeasureArgs& args) {
  const bool ellipse_fit = args.method == "ellipse-fit";
  const std::span<const char* const> others = ellipse_fit
                                                  ? std::span<const char* const>(kMarchingCubesOnly)
                                                  : std::span<const char* const>(kEllipseFitOnly);
  for (const char* name : others) {
    if (args.given.count(name)) {
      throw BadInput(std::string(name) +
                     (ellipse_fit ? " applies to the marching cubes, not to --method ellipse-fit"
                                  : " applies only with --method ellipse-fit"));
    }
  }
}

MeasuredStack measure_ellipse_fit(const EllipseFitInput& in, const EllipseFitOptions& options) {
  processing::EllipseFitSettings settings;
  settings.iso = single_level(in.iso);
  settings.combine = *processing::parse_ellipse_combine(options.combine);
  settings.spline = options.spline;
  settings.supersample = options.supersample;
  settings.min_object_um3 = in.min_object_um3;
  const acquisition::StackInfo& info = in.info;
  const processing::Grid grid{static_cast<int>(info.size_x), static_cast<int>(info.size_y),
                              info.size_z, in.voxel_um[0], in.voxel_um[1]};
  // Evenly spaced slices from the first plane's z (the model's assumption).
  const double z0 = info.plane_position_z_um(in.channel, 0).value_or(0.0);
  processing::EllipseFitMeasurer measurer(grid, z0, in.voxel_um[2], settings);
  for (int z = 0; z < info.size_z; ++z) {
    const drivers::Frame plane = in.planes.read(z);
    measurer.push(
        z, processing::SliceView{static_cast<int>(plane.width), static_cast<int>(plane.height),
                                 plane.format == drivers::PixelFormat::Mono16 ? 16 : 8,
                                 plane.pixels.data(), 0});
  }
  const processing::MeasurementResult result = measurer.result();

  const std::string name = info.channel_names[in.channel].empty() ? std::to_string(in.channel)
                                                                  : info.channel_names[in.channel];
  processing::MeasureSettings common;
  common.iso = settings.iso;
  common.min_object_um3 = settings.min_object_um3;
  acquisition::StackDescription stack{info.path,
                                      static_cast<int>(info.size_x),
                                      static_cast<int>(info.size_y),
                                      info.size_z,
                                      in.voxel_um,
                                      info.channel_names};
  nlohmann::json report = acquisition::measurement_report(
      stack, {{name, "", common, result, std::nullopt, {}, in.planes.local_operator()}}, {});
  // Only what the ellipse fit uses: the marching cubes' own settings do not apply.
  nlohmann::json& s = report["settings"];
  for (const char* key : {"vertices", "ambiguity", "prefilter", "gaussian_sigma_um",
                          "blur_sigma_um", "auto_iso_stride", "threads", "axial_scale"}) {
    s.erase(key);
  }
  s["method"] = "ellipse-fit";
  s["ellipse_fit"] = {{"combine", processing::to_string(settings.combine)},
                      {"spline", settings.spline},
                      {"supersample", settings.supersample}};
  const std::string header = fmt::format(
      "stack {}: {}x{}x{}, voxel {:.4f} x {:.4f} x {:.4f} um, channel {}, ellipse fit ({}{}, {}x), iso {}",
      info.path.string(), info.size_x, info.size_y, info.size_z, in.voxel_um[0], in.voxel_um[1],
      in.voxel_um[2], name, processing::to_string(settings.combine), settings.spline ? ", spline" : "",
      settings.supersample, settings.iso);
  return {info, in.voxel_um, name, std::move(report), {}, header};
}

}  // namespace pinhole::cli
