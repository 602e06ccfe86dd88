// `pinhole measure STACK --method dividing-cubes`: the 1998 report's octree of
// cubes on the raw samples, in the report schema with the method in its
// settings; and which options each method refuses.
#include <cmath>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "ellipse_fit_measure.hpp"
#include "measure_args.hpp"
#include "pinhole/acquisition/report/report.hpp"
#include "pinhole/processing/dividing_cubes.hpp"
#include "pinhole/processing/estimate_iso.hpp"

namespace pinhole::cli {

namespace {

constexpr int kDefaultLevels = 4;

// Why each marching-cubes option has no meaning for dividing cubes.
struct Refusal {
  const char* option;
  const char* reason;
};
constexpr Refusal kMarchingOnly[] = {
    {"--vertices", "it places no surface vertices"},
    {"--ambiguity", "its cubes have no ambiguous faces to resolve"},
    {"--gaussian-sigma-um", "it measures the raw samples, without a prefilter"},
    {"--blur-sigma-um", "the blur-bias correction needs marching cubes' surface"},
    {"--mesh", "it makes no surface mesh"},
    {"--mesh-object", "it makes no surface mesh"},
};

// --min-cube as a fraction of a voxel edge: "0.0625" or "1/16".
int levels_of_min_cube(const std::string& text) {
  const std::string allowed =
      ": expected 1, 1/2, 1/4, ... 1/64 of a voxel edge (or 0.5, 0.25, ... 0.015625)";
  double fraction = 0;
  std::size_t used = 0;
  try {
    if (const std::size_t slash = text.find('/'); slash != std::string::npos) {
      std::size_t den_used = 0;
      const double num = std::stod(text.substr(0, slash), &used);
      const std::string den_text = text.substr(slash + 1);
      const double den = std::stod(den_text, &den_used);
      if (used == slash && den_used == den_text.size() && den != 0)
        fraction = num / den, used = text.size();
    } else {
      fraction = std::stod(text, &used);
    }
  } catch (const std::exception&) {
    used = 0;
  }
  const std::optional<int> levels = processing::levels_for_min_cube(fraction);
  if (used != text.size() || !levels) throw BadInput("--min-cube " + text + allowed);
  return *levels;
}

int levels_of(const MeasureArgs& args) {
  if (!args.min_cube.empty()) return levels_of_min_cube(args.min_cube);
  return args.levels >= 0 ? args.levels : kDefaultLevels;
}

// The half-maximum level of the raw samples (estimate_iso.hpp), as marching
// cubes finds it without a prefilter: the file is read once for it, a few
// planes at a time.
processing::IsoEstimate auto_iso(acquisition::StackReader& reader, int channel) {
  const processing::IsoEstimate estimate =
      processing::estimate_iso(reader.info().size_z, [&](int z) {
        const auto plane = std::make_shared<const drivers::Frame>(reader.read_plane(channel, z));
        return processing::ReadSlice{plane_view(*plane), plane};
      });
  if (!estimate.valid)
    throw BadInput("--iso auto: " + estimate.note + "; give the level with --iso");
  return estimate;
}

}  // namespace

void check_method_options(const MeasureArgs& args) {
  check_ellipse_fit_options(args);
  if (args.given.count("--local-operator") && args.method != "marching-cubes" &&
      args.method != "ellipse-fit") {
    throw BadInput("--local-operator applies to --method marching-cubes and ellipse-fit only (the method is " +
                   args.method + ")");
  }
  const bool dividing = args.method == "dividing-cubes";
  if (!dividing) {
    for (const char* option : {"--min-cube", "--levels"}) {
      if (args.given.count(option)) {
        throw BadInput(std::string(option) +
                       " applies to --method dividing-cubes only (the method is " + args.method +
                       ")");
      }
    }
    return;
  }
  auto refuse = [](const std::string& option, const char* reason) {
    throw BadInput(option + " does not apply to --method dividing-cubes: " + reason);
  };
  for (const Refusal& r : kMarchingOnly) {
    if (args.given.count(r.option)) refuse(r.option, r.reason);
  }
  if (args.given.count("--prefilter") && args.prefilter != "none") {
    refuse("--prefilter " + args.prefilter,
           "it measures the raw samples (give --prefilter none or leave it out)");
  }
  if (args.auto_iso_stride != 1)
    refuse("--auto-iso-stride", "its auto iso comes from every plane of the file");
  if (args.threads != 1) refuse("--threads", "it measures on one thread");
  if (args.given.count("--min-cube") && args.given.count("--levels")) {
    throw BadInput("give --min-cube or --levels, not both");
  }
  if (args.given.count("--levels") &&
      (args.levels < 0 || args.levels > processing::kMaxDividingLevels)) {
    throw BadInput("--levels " + std::to_string(args.levels) + ": expected 0.." +
                   std::to_string(processing::kMaxDividingLevels) +
                   " (the smallest cube 1 to 1/64 of a voxel edge)");
  }
}

MeasuredStack measure_with_dividing_cubes(const MeasureArgs& args) {
  acquisition::StackReader reader(args.stack);
  const acquisition::StackInfo& info = reader.info();
  const int c = channel_index(info, args.channel);
  const auto voxel = voxel_size(info, args.voxel_um);
  if (info.size_z < 2) {
    throw BadInput(args.stack + ": a stack needs at least 2 planes to measure (has " +
                   std::to_string(info.size_z) + ")");
  }
  processing::DividingCubesSettings settings;
  settings.levels = levels_of(args);
  settings.min_object_um3 = args.min_object_um3;
  settings.axial_scale = args.axial_scale;
  std::vector<double> levels = iso_levels(args.iso);
  std::optional<processing::IsoEstimate> estimate;
  if (levels.empty()) {
    estimate = auto_iso(reader, c);
    levels.push_back(estimate->iso);
  }
  const processing::Grid grid{static_cast<int>(info.size_x), static_cast<int>(info.size_y),
                              info.size_z, voxel[0], voxel[1]};
  // One measurer per level, fed in the same pass; the first is the report's.
  std::vector<processing::DividingCubesMeasurer> measurers;
  for (double level : levels) {
    settings.iso = level;
    measurers.emplace_back(grid, settings);
  }
  for (int z = 0; z < info.size_z; ++z) {
    const drivers::Frame plane = reader.read_plane(c, z);
    const double z_um = info.plane_position_z_um(c, z).value_or(z * voxel[2]);
    for (auto& m : measurers) m.push(z, z_um, plane_view(plane));
  }
  std::vector<processing::MeasurementResult> results;
  for (const auto& m : measurers) results.push_back(m.result());
  if (estimate && !estimate->note.empty())
    results.front().warnings.push_back("auto iso: " + estimate->note);

  // What the report's settings say besides the method: the level as used
  // (auto or given), no prefilter.
  processing::MeasureSettings reported;
  if (!estimate) reported.iso = levels.front();
  reported.prefilter = processing::Prefilter::None;
  reported.min_object_um3 = settings.min_object_um3;
  reported.axial_scale = settings.axial_scale;
  settings.iso = levels.front();
  const std::string name =
      info.channel_names[c].empty() ? std::to_string(c) : info.channel_names[c];
  acquisition::StackDescription stack{info.path,
                                      static_cast<int>(info.size_x),
                                      static_cast<int>(info.size_y),
                                      info.size_z,
                                      voxel,
                                      info.channel_names};
  acquisition::ChannelMeasurement channel{name, "", reported, results.front()};
  channel.dividing_cubes = settings;
  nlohmann::json report = acquisition::measurement_report(stack, {channel}, {});
  if (results.size() > 1) {
    report["iso_series"] = iso_series_json(
        name, results.front(),
        std::vector<processing::MeasurementResult>(results.begin() + 1, results.end()));
  }
  return {info, voxel, name, std::move(report), {}, {}};
}

}  // namespace pinhole::cli
