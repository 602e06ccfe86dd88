// `pinhole measure STACK.tif`: re-measures a saved stack with the same measurer
// and the same report schema as a live scan (--method dividing-cubes:
// dividing_measure.cpp); the options of both methods.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>
#include <cstdio>
#include <sstream>

#include "batch_measure.hpp"
#include <fmt/format.h>

#include "binary_measure.hpp"
#include "commands.hpp"
#include "existing_outputs.hpp"
#include "ellipse_fit_measure.hpp"
#include "filtered_planes.hpp"
#include "measure_args.hpp"
#include "measure_settings_choice.hpp"
#include "psf_estimate_option.hpp"
#include "pinhole/acquisition/report/report.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "pinhole/processing/iso_series.hpp"
#include "pinhole/processing/streaming_measurer.hpp"

namespace pinhole::cli {

namespace {

// The slices an auto iso waits for are in the file already: the measurer
// keeps none of them and reads each back from the file (memory: a few planes,
// however deep the stack), through the same local operator as when pushed.
class StackFileStore final : public processing::SliceStore {
 public:
  explicit StackFileStore(const FilteredPlanes& planes) : planes_(planes) {}
  void keep(int, const processing::SliceView&) override {}
  bool loads_pushed_slices() const override { return true; }
  void load(int k, void* out, std::size_t bytes) override {
    const drivers::Frame plane = planes_.read(k);
    if (plane.pixels.size() != bytes) throw std::runtime_error("plane " + std::to_string(k) + " changed size on a second read");
    std::memcpy(out, plane.pixels.data(), bytes);
  }

 private:
  const FilteredPlanes& planes_;
};

// The settings the command line gave, for choose_measure_settings(): the
// others come from the stack's record, else the defaults.
MeasureOptions options_of(const MeasureArgs& a) {
  MeasureOptions m;
  const auto given = [&](const char* option) { return a.given.count(option) > 0; };
  if (given("--iso")) m.iso = a.iso;
  if (given("--vertices")) m.vertices = a.vertices;
  if (given("--ambiguity")) m.ambiguity = a.ambiguity;
  if (given("--prefilter")) m.prefilter = a.prefilter;
  if (given("--gaussian-sigma-um")) m.gaussian_sigma_um = a.gaussian_sigma_um;
  if (given("--blur-sigma-um")) m.blur_sigma_um = a.blur_sigma_um;
  if (given("--min-object-um3")) m.min_object_um3 = a.min_object_um3;
  if (given("--axial-scale")) m.axial_scale = a.axial_scale;
  if (given("--auto-iso-stride")) m.auto_iso_stride = a.auto_iso_stride;
  if (given("--threads")) m.threads = a.threads;
  if (given("--unmix")) m.unmix = a.unmix;
  if (given("--bleach-passes")) m.bleach_passes = a.bleach_passes;
  m.ignore_stack_settings = a.no_stack_settings;
  return m;
}

// Writes the --mesh file; returns what the report says of it (where, how many triangles).
nlohmann::json write_mesh(const MeasureArgs& args, const processing::StreamingMeasurer& measurer) {
  processing::SurfaceMesh mesh = measurer.mesh();
  if (args.mesh_object >= 0) {
    const auto result = measurer.result();
    const bool listed = std::any_of(result.objects.begin(), result.objects.end(),
                                    [&](const auto& o) { return o.id == args.mesh_object; });
    if (!listed) {
      throw BadInput("--mesh-object " + std::to_string(args.mesh_object) + ": no such object (the stack has " +
                     std::to_string(result.objects.size()) + " listed objects, ids 1.." +
                     std::to_string(result.objects.size()) + ")");
    }
    mesh = processing::select_object(mesh, args.mesh_object);
  }
  try {
    processing::write_mesh_file(mesh, args.mesh);
  } catch (const std::exception& e) {
    throw BadInput(std::string("--mesh ") + e.what());
  }
  return {{"file", std::filesystem::absolute(args.mesh).string()},
          {"object", args.mesh_object >= 0 ? nlohmann::json(args.mesh_object) : nlohmann::json()},
          {"triangles", mesh.triangles.size()}};
}

// --method binary-*: the options that apply, the others refused rather than ignored.
BinaryMeasureOptions binary_options(const MeasureArgs& a, const std::array<double, 3>& voxel) {
  const MeasureArgs defaults;
  const std::pair<bool, const char*> marching_cubes_only[] = {
      {a.vertices != defaults.vertices, "--vertices"},   {a.ambiguity != defaults.ambiguity, "--ambiguity"},
      {a.prefilter != defaults.prefilter, "--prefilter"}, {!a.gaussian_sigma_um.empty(), "--gaussian-sigma-um"},
      {!a.blur_sigma_um.empty(), "--blur-sigma-um"},      {!a.mesh.empty() || a.mesh_object >= 0, "--mesh"},
      {a.auto_iso_stride != 1, "--auto-iso-stride"},      {a.threads != 1, "--threads"}};
  for (const auto& [given, option] : marching_cubes_only) {
    if (given) throw BadInput(std::string(option) + " applies to marching cubes, not to --method " + a.method);
  }
  const std::vector<double> levels = iso_levels(a.iso);
  if (levels.size() > 1) throw BadInput("--method " + a.method + " takes one --iso level (or none, for a mask)");
  BinaryMeasureOptions o;
  o.method = *binary_method(a.method);
  if (!levels.empty()) o.level = levels.front();
  o.voxel_um = {voxel[0], voxel[1], voxel[2] * a.axial_scale};
  o.min_object_um3 = a.min_object_um3;
  o.json = a.json;
  return o;
}

int measure(const MeasureArgs& args) {
  if (binary_method(args.method)) {
    acquisition::StackReader reader(args.stack);
    const int c = channel_index(reader.info(), args.channel);
    return measure_binary(reader, c, binary_options(args, voxel_size(reader.info(), args.voxel_um)));
  }
  print_report(args, measure_stack(args));
  return kExitOk;
}

}  // namespace

MeasuredStack measure_stack(const MeasureArgs& args) {
  if (binary_method(args.method)) throw BadInput("--method " + args.method + " prints its own table");
  if (args.method == "dividing-cubes") return measure_with_dividing_cubes(args);
  if (!args.mesh.empty()) {
    const std::string ext = std::filesystem::path(args.mesh).extension().string();
    if (ext != ".ply" && ext != ".stl") throw BadInput("--mesh " + args.mesh + ": the file must end in .ply or .stl");
    refuse_existing_outputs({args.mesh}, args.force, "--mesh file");
  } else if (args.mesh_object >= 0) {
    throw BadInput("--mesh-object needs --mesh FILE");
  }
  acquisition::StackReader reader(args.stack);
  const acquisition::StackInfo& info = reader.info();
  const int c = channel_index(info, args.channel);
  const auto voxel = voxel_size(info, args.voxel_um);
  std::optional<processing::LocalOperator> local_operator;
  try {
    if (!args.local_operator.empty()) local_operator = processing::parse_local_operator(args.local_operator);
  } catch (const std::invalid_argument& e) {
    throw BadInput(std::string("--local-operator ") + e.what());
  }
  if (args.method == "ellipse-fit") {
    const FilteredPlanes planes(reader, c, local_operator,
                                CorrectedPlanes::make(reader, c, args.unmix, args.bleach_passes));
    return measure_ellipse_fit({info, planes, c, voxel, args.iso, args.min_object_um3}, args.ellipse_fit);
  }
  ChosenSettings chosen = choose_measure_settings(options_of(args), info, c);
  std::shared_ptr<const CorrectedPlanes> corrected;
  try {
    corrected = CorrectedPlanes::make(reader, c, chosen.unmix, chosen.bleach_passes);
  } catch (const BadInput& e) {
    if (!args.unmix.empty() || chosen.unmix.empty()) throw;
    throw BadInput(std::string(e.what()) +
                   " (the stack records that its scan unmixed this channel with that file: "
                   "pass --unmix FILE, or --no-stack-settings)");
  }
  const FilteredPlanes planes(reader, c, local_operator, corrected);
  if (chosen.estimate_psf) {
    use_psf_estimate(chosen, chosen.estimate_required ? estimate_stack_psf(reader, c, voxel)
                                                      : read_stack_psf(reader, c, voxel));
  }
  processing::MeasureSettings settings = chosen.settings;
  settings.keep_mesh = !args.mesh.empty();
  if (info.size_z < 2) throw BadInput(args.stack + ": a stack needs at least 2 planes to measure (has " + std::to_string(info.size_z) + ")");

  const processing::Grid grid{static_cast<int>(info.size_x), static_cast<int>(info.size_y), info.size_z, voxel[0],
                              voxel[1]};
  const std::vector<double>& levels = chosen.iso_levels;
  if (levels.size() > 1 && !args.mesh.empty()) throw BadInput("--mesh needs a single --iso level");
  // The first level is the report's; the others come from the same pass over the file.
  processing::StreamingMeasurer measurer(
      grid, settings, settings.iso ? nullptr : std::make_unique<StackFileStore>(planes));
  std::optional<processing::IsoSeriesMeasurer> others;
  if (levels.size() > 1) others.emplace(grid, settings, std::vector<double>(levels.begin() + 1, levels.end()));
  for (int z = 0; z < info.size_z; ++z) {
    // Shared with the measurer, which keeps the planes it still needs instead of copies.
    const auto plane = std::make_shared<const drivers::Frame>(planes.read(z));
    const processing::SliceView view = plane_view(*plane);
    // Exact per-plane z from the file when it has it (pinhole writes the stage read-back).
    const double z_um = info.plane_position_z_um(c, z).value_or(z * voxel[2]);
    measurer.push(z, z_um, view, plane);
    if (others) others->push(z, z_um, view);
  }
  nlohmann::json mesh_file;
  if (!args.mesh.empty()) mesh_file = write_mesh(args, measurer);
  const std::string name = info.channel_names[c].empty() ? std::to_string(c) : info.channel_names[c];
  acquisition::StackDescription stack{info.path, static_cast<int>(info.size_x), static_cast<int>(info.size_y),
                                      info.size_z, voxel, info.channel_names};
  nlohmann::json report = acquisition::measurement_report(
      stack, {{name, "", settings, measurer.result(), std::nullopt, chosen.source, local_operator}}, {});
  report["settings"]["psf"] = chosen.psf;
  if (corrected) report["corrections"] = corrected->record();
  for (const std::string& w : chosen.warnings) report["warnings"].push_back(w);
  if (others) report["iso_series"] = iso_series_json(name, measurer.result(), others->result());
  if (!mesh_file.is_null()) report["mesh"] = mesh_file;
  std::vector<std::string> notes;
  // What the stack changed; the record's other settings are the defaults.
  if (!chosen.from_stack.empty()) {
    std::string line;
    for (const std::string& k : chosen.from_stack_not_default) line += (line.empty() ? "" : ", ") + k;
    const std::size_t same = chosen.from_stack.size() - chosen.from_stack_not_default.size();
    if (line.empty()) line = "only the defaults";
    else if (same > 0) line += " (" + std::to_string(same) + " more, as the defaults)";
    notes.push_back("settings from the stack: " + line);
  }
  notes.push_back(describe_psf(chosen));
  if (!mesh_file.is_null()) {
    notes.push_back(fmt::format("mesh   {} ({} triangles{})", mesh_file["file"].get<std::string>(),
                                mesh_file["triangles"].get<std::size_t>(),
                                args.mesh_object >= 0 ? fmt::format(", object {}", args.mesh_object) : ""));
  }
  return {info, voxel, name, std::move(report), std::move(notes), {}};
}

void add_measure_options(CLI::App& cmd, MeasureArgs& args) {
  cmd.add_option("STACK", args.stacks,
                 "OME-TIFF, ImageJ TIFF or plain multi-page TIFF; several, a directory or a pattern: one table")
      ->required();
  cmd.add_option("--channel", args.channel, "channel name or 0-based index (default: the first)");
  cmd.add_option("--method", args.method,
                 "marching-cubes: the triangulated iso-surface (area and volume); dividing-cubes: the "
                 "1998 report's octree of cubes (volume; its area is biased about 1.5x, docs/measurement.md); "
                 "for a binary (segmented) stack, binary-crofton (area by Crofton's formula) or binary-faces "
                 "(exposed voxel faces); ellipse-fit: the report's cumulative space of fitted ellipses")
      ->check(CLI::IsMember({"marching-cubes", "dividing-cubes", "binary-crofton", "binary-faces", "ellipse-fit"}))
      ->capture_default_str();
  cmd.add_option("--min-cube", args.min_cube,
                 "dividing-cubes: smallest cube in voxel edges, 1, 1/2, ... 1/64 (default 1/16)");
  cmd.add_option("--levels", args.levels, "dividing-cubes: smallest cube 1/2^L of a voxel edge, L = 0..6");
  cmd.add_option("--iso", args.iso, "iso level in grey values, 'auto', or L1,L2,... for a threshold series (default: the stack's, else auto)");
  cmd.add_option("--vertices", args.vertices, "vertex placement (default: the stack's, else exact)")
      ->check(CLI::IsMember({"exact", "midpoint"}));
  cmd.add_option("--ambiguity", args.ambiguity, "ambiguous-face rule (default: the stack's, else asymptotic)")
      ->check(CLI::IsMember({"asymptotic", "larger-volume", "smaller-volume"}));
  cmd.add_option("--prefilter", args.prefilter, "filter applied to every slice first (default: the stack's, else gaussian-3d)")
      ->check(CLI::IsMember({"none", "median-2d", "median-3d", "gaussian-3d"}));
  cmd.add_option("--local-operator", args.local_operator,
                 "2-D operator on every slice before anything else: mean, median, maximum (dilation), "
                 "minimum (erosion), opening, closing; NAME or NAME:SIZE, SIZE odd 3..15 (default 3)");
  cmd.add_option("--unmix", args.unmix,
                 "bleed-through matrix file (pinhole calibrate bleedthrough): unmix the channel against the "
                 "other channel the matrix names before measuring");
  cmd.add_option("--bleach-passes", args.bleach_passes,
                 "bleach-normalise the channel as a stack of N interleaved upward passes (N >= 2)")
      ->check(CLI::PositiveNumber);
  add_ellipse_fit_options(cmd, args.ellipse_fit);
  cmd.add_option("--gaussian-sigma-um", args.gaussian_sigma_um, "gaussian-3d prefilter sigmas X,Y,Z in um");
  cmd.add_option("--blur-sigma-um", args.blur_sigma_um,
                 "blur of the data (PSF) as Gaussian sigmas X,Y,Z in um, 'none', or 'estimate' (read from "
                 "the stack's own boundaries): corrects the blur bias "
                 "(default: the stack's, else from its optics metadata, else estimated from the data, else none)");
  cmd.add_option("--voxel-um", args.voxel_um, "voxel size X,Y,Z in um when the file lacks it");
  cmd.add_option("--min-object-um3", args.min_object_um3,
                 "list only objects at least this big; smaller ones are counted (default: the stack's, else 10, "
                 "as the example plans)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--axial-scale", args.axial_scale, "z scale for refractive-index mismatch")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--mesh", args.mesh, "also write the measured surface as binary PLY or STL (by extension)");
  cmd.add_option("--mesh-object", args.mesh_object, "with --mesh: only this object's surface (its id)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--auto-iso-stride", args.auto_iso_stride,
                 "iso auto from every N-th plane (N passes: a multi-pass scan's live level)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--threads", args.threads,
                 "threads measuring slabs in parallel (the numbers do not depend on it)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd.add_flag("--no-stack-settings", args.no_stack_settings,
                "ignore the measurement settings the stack recorded (its optics still give the PSF)");
  cmd.add_flag("--json", args.json, "print the report as JSON (the schema of pinhole scan)");
}

void note_given_options(const CLI::App& cmd, MeasureArgs& args) {
  if (!args.stacks.empty()) args.stack = args.stacks.front();
  for (const CLI::Option* option : cmd.get_options()) {
    if (option->count() > 0 && !option->get_lnames().empty()) args.given.insert("--" + option->get_lnames()[0]);
  }
}

CLI::App* add_measure_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("measure", "measure the objects of a saved stack (OME-TIFF or TIFF)");
  auto args = std::make_shared<MeasureArgs>();
  auto batch = std::make_shared<BatchOptions>();
  add_measure_options(*cmd, *args);
  add_batch_options(*cmd, *batch);
  add_force_flag(*cmd, args->force, "the --mesh file");
  cmd->callback([&action, args, batch, cmd] {
    note_given_options(*cmd, *args);
    const bool several = is_batch(*args, *batch, *cmd);
    action = [args, batch, several] {
      try {
        check_method_options(*args);
        if ((!args->unmix.empty() || args->bleach_passes > 0) &&
            (args->method == "dividing-cubes" || binary_method(args->method))) {
          throw BadInput("--unmix and --bleach-passes apply to marching-cubes and ellipse-fit, not to --method " +
                         args->method);
        }
        return several ? measure_batch(*args, *batch) : measure(*args);
      } catch (const BadInput& e) {
        std::fprintf(stderr, "pinhole measure: %s\n", e.what());
        return kExitBadInput;
      } catch (const acquisition::TiffError& e) {
        std::fprintf(stderr, "pinhole measure: %s\n", e.what());
        return kExitBadInput;
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "pinhole measure: %s: %s\n", args->stack.c_str(), e.what());
        return kExitBadInput;
      }
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
