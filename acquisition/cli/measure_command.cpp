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

#include "binary_measure.hpp"
#include "commands.hpp"
#include "measure_args.hpp"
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
// however deep the stack).
class StackFileStore final : public processing::SliceStore {
 public:
  StackFileStore(acquisition::StackReader& reader, int channel) : reader_(reader), channel_(channel) {}
  void keep(int, const processing::SliceView&) override {}
  bool loads_pushed_slices() const override { return true; }
  void load(int k, void* out, std::size_t bytes) override {
    const drivers::Frame plane = reader_.read_plane(channel_, k);
    if (plane.pixels.size() != bytes) throw std::runtime_error("plane " + std::to_string(k) + " changed size on a second read");
    std::memcpy(out, plane.pixels.data(), bytes);
  }

 private:
  acquisition::StackReader& reader_;
  int channel_;
};

processing::MeasureSettings settings_of(const MeasureArgs& a) {
  processing::MeasureSettings s;
  if (const std::vector<double> levels = iso_levels(a.iso); !levels.empty()) s.iso = levels.front();
  s.vertices = *processing::parse_vertex_mode(a.vertices);
  s.ambiguity = *processing::parse_ambiguity_mode(a.ambiguity);
  s.prefilter = *processing::parse_prefilter(a.prefilter);
  if (!a.gaussian_sigma_um.empty()) s.gaussian_sigma_um = parse_triple(a.gaussian_sigma_um, "--gaussian-sigma-um", false);
  if (!a.blur_sigma_um.empty() && !wants_psf_estimate(a)) s.blur_sigma_um = parse_triple(a.blur_sigma_um, "--blur-sigma-um", true);
  s.min_object_um3 = a.min_object_um3;
  s.axial_scale = a.axial_scale;
  s.keep_mesh = !a.mesh.empty();
  s.auto_iso_stride = a.auto_iso_stride;
  s.threads = a.threads;
  return s;
}

void write_mesh(const MeasureArgs& args, const processing::StreamingMeasurer& measurer) {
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
  if (!args.mesh.empty()) {
    const std::string ext = std::filesystem::path(args.mesh).extension().string();
    if (ext != ".ply" && ext != ".stl") throw BadInput("--mesh " + args.mesh + ": the file must end in .ply or .stl");
  } else if (args.mesh_object >= 0) {
    throw BadInput("--mesh-object needs --mesh FILE");
  }
  acquisition::StackReader reader(args.stack);
  const acquisition::StackInfo& info = reader.info();
  const int c = channel_index(info, args.channel);
  const auto voxel = voxel_size(info, args.voxel_um);
  processing::MeasureSettings settings = settings_of(args);
  const auto psf = apply_psf_estimate(args, reader, c, voxel, settings);  // --blur-sigma-um estimate
  if (info.size_z < 2) throw BadInput(args.stack + ": a stack needs at least 2 planes to measure (has " + std::to_string(info.size_z) + ")");

  const processing::Grid grid{static_cast<int>(info.size_x), static_cast<int>(info.size_y), info.size_z, voxel[0],
                              voxel[1]};
  const std::vector<double> levels = iso_levels(args.iso);
  if (levels.size() > 1 && !args.mesh.empty()) throw BadInput("--mesh needs a single --iso level");
  // The first level is the report's; the others come from the same pass over the file.
  processing::StreamingMeasurer measurer(
      grid, settings, settings.iso ? nullptr : std::make_unique<StackFileStore>(reader, c));
  std::optional<processing::IsoSeriesMeasurer> others;
  if (levels.size() > 1) others.emplace(grid, settings, std::vector<double>(levels.begin() + 1, levels.end()));
  for (int z = 0; z < info.size_z; ++z) {
    // Shared with the measurer, which keeps the planes it still needs instead of copies.
    const auto plane = std::make_shared<const drivers::Frame>(reader.read_plane(c, z));
    const processing::SliceView view = plane_view(*plane);
    // Exact per-plane z from the file when it has it (pinhole writes the stage read-back).
    const double z_um = info.plane_position_z_um(c, z).value_or(z * voxel[2]);
    measurer.push(z, z_um, view, plane);
    if (others) others->push(z, z_um, view);
  }
  if (!args.mesh.empty()) write_mesh(args, measurer);
  const std::string name = info.channel_names[c].empty() ? std::to_string(c) : info.channel_names[c];
  acquisition::StackDescription stack{info.path, static_cast<int>(info.size_x), static_cast<int>(info.size_y),
                                      info.size_z, voxel, info.channel_names};
  nlohmann::json report = acquisition::measurement_report(stack, {{name, "", settings, measurer.result()}}, {});
  if (others) report["iso_series"] = iso_series_json(name, measurer.result(), others->result());
  if (psf) record_psf_estimate(report, *psf);
  if (psf && !args.json) std::printf("blur: estimated from the data: %s\n", describe_psf(*psf).c_str());
  print_report(args, info, voxel, name, report);
  return kExitOk;
}

}  // namespace

CLI::App* add_measure_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("measure", "measure the objects of a saved stack (OME-TIFF or TIFF)");
  auto args = std::make_shared<MeasureArgs>();
  cmd->add_option("STACK", args->stack, "OME-TIFF, ImageJ TIFF or plain multi-page TIFF")->required();
  cmd->add_option("--channel", args->channel, "channel name or 0-based index (default: the first)");
  cmd->add_option("--method", args->method,
                  "marching-cubes: the triangulated iso-surface (area and volume); dividing-cubes: the "
                  "1998 report's octree of cubes (volume; its area is biased about 1.5x, docs/measurement.md); "
                  "for a binary (segmented) stack, binary-crofton (area by Crofton's formula) or binary-faces "
                  "(exposed voxel faces)")
      ->check(CLI::IsMember({"marching-cubes", "dividing-cubes", "binary-crofton", "binary-faces"}))
      ->capture_default_str();
  cmd->add_option("--min-cube", args->min_cube,
                  "dividing-cubes: smallest cube in voxel edges, 1, 1/2, ... 1/64 (default 1/16)");
  cmd->add_option("--levels", args->levels, "dividing-cubes: smallest cube 1/2^L of a voxel edge, L = 0..6");
  cmd->add_option("--iso", args->iso, "iso level in grey values, 'auto', or L1,L2,... for a threshold series")->capture_default_str();
  cmd->add_option("--vertices", args->vertices, "vertex placement")
      ->check(CLI::IsMember({"exact", "midpoint"}))->capture_default_str();
  cmd->add_option("--ambiguity", args->ambiguity, "ambiguous-face rule")
      ->check(CLI::IsMember({"asymptotic", "larger-volume", "smaller-volume"}))->capture_default_str();
  cmd->add_option("--prefilter", args->prefilter, "filter applied to every slice first")
      ->check(CLI::IsMember({"none", "median-2d", "median-3d", "gaussian-3d"}))->capture_default_str();
  cmd->add_option("--gaussian-sigma-um", args->gaussian_sigma_um, "gaussian-3d prefilter sigmas X,Y,Z in um");
  cmd->add_option("--blur-sigma-um", args->blur_sigma_um,
                  "blur of the data (PSF) as Gaussian sigmas X,Y,Z in um: corrects the blur bias; "
                  "'estimate' reads it from the stack's own boundaries");
  cmd->add_option("--voxel-um", args->voxel_um, "voxel size X,Y,Z in um when the file lacks it");
  cmd->add_option("--min-object-um3", args->min_object_um3, "list only objects at least this big")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--axial-scale", args->axial_scale, "z scale for refractive-index mismatch")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--mesh", args->mesh, "also write the measured surface as binary PLY or STL (by extension)");
  cmd->add_option("--mesh-object", args->mesh_object, "with --mesh: only this object's surface (its id)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--auto-iso-stride", args->auto_iso_stride,
                  "iso auto from every N-th plane (N passes: a multi-pass scan's live level)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args->threads,
                  "threads measuring slabs in parallel (the numbers do not depend on it)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print the report as JSON (the schema of pinhole scan)");
  cmd->callback([&action, args, cmd] {
    for (const CLI::Option* option : cmd->get_options()) {
      if (option->count() > 0 && !option->get_lnames().empty()) args->given.insert("--" + option->get_lnames()[0]);
    }
    action = [args] {
      try {
        check_method_options(*args);
        return args->method == "dividing-cubes" ? measure_with_dividing_cubes(*args) : measure(*args);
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
