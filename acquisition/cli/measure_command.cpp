// `pinhole measure STACK.tif`: re-measures a saved stack with the same measurer
// and the same report schema as a live scan, with the settings the stack
// recorded unless the command line says otherwise (measure_settings_choice.hpp).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>
#include <cstdio>
#include <sstream>

#include "bad_input.hpp"
#include "commands.hpp"
#include "measure_settings_choice.hpp"
#include "result_table.hpp"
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

struct MeasureArgs {
  std::string stack;
  std::string channel;  // name or index; empty = the first
  std::string voxel_um;  // "X,Y,Z"
  MeasureOptions settings;  // each empty unless given
  bool json = false;
  std::string mesh;     // output .ply / .stl; empty = none
  int mesh_object = -1; // only this object's surface; -1 = all
};

// Where CLI11 puts the setting options; MeasureOptions gets those given.
struct OptionText {
  std::string iso, vertices, ambiguity, prefilter, gaussian_sigma_um, blur_sigma_um;
  double min_object_um3 = 0.0, axial_scale = 1.0;
  int auto_iso_stride = 1, threads = 1;
};

int channel_index(const acquisition::StackInfo& info, const std::string& wanted) {
  if (wanted.empty()) return 0;
  for (int c = 0; c < info.size_c; ++c) {
    if (info.channel_names[c] == wanted) return c;
  }
  std::size_t used = 0;
  int index = -1;
  try {
    index = std::stoi(wanted, &used);
  } catch (const std::exception&) {
  }
  if (used != wanted.size() || index < 0 || index >= info.size_c) {
    std::string names;
    for (int c = 0; c < info.size_c; ++c) names += (c ? ", " : "") + std::to_string(c) + "=" + info.channel_names[c];
    throw BadInput("--channel " + wanted + ": no such channel (the stack has " + names + ")");
  }
  return index;
}

std::array<double, 3> voxel_size(const acquisition::StackInfo& info, const std::string& given) {
  if (!given.empty()) return parse_triple(given, "--voxel-um", false);
  if (!info.voxel_um.complete()) {
    throw BadInput(info.path.string() + ": the file does not give the voxel size in physical units; pass --voxel-um X,Y,Z");
  }
  return {*info.voxel_um.x, *info.voxel_um.y, *info.voxel_um.z};
}

// Every level's objects, the report's own level first.
nlohmann::json iso_series_json(const std::string& channel, const processing::MeasurementResult& first,
                               const std::vector<processing::MeasurementResult>& others) {
  nlohmann::json series = nlohmann::json::array();
  auto add = [&](const processing::MeasurementResult& r) {
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& o : r.objects) objects.push_back(acquisition::object_json(channel, o));
    series.push_back({{"iso", r.iso}, {"small_objects", r.small_objects}, {"objects", objects}});
  };
  add(first);
  for (const auto& r : others) add(r);
  return series;
}

void print_iso_series(std::FILE* out, const nlohmann::json& series) {
  std::fprintf(out, "\nthreshold series (one pass):\n%10s %7s %14s %14s %14s\n", "iso", "object", "volume um3",
               "area um2", "sphericity");
  for (const auto& level : series) {
    for (const auto& o : level["objects"]) {
      std::fprintf(out, "%10g %7d %14.3f %14.3f %14.4f\n", level["iso"].get<double>(), o["id"].get<int>(),
                   o["volume_um3"].get<double>(), o["area_um2"].get<double>(), o["sphericity"].get<double>());
    }
    if (level["objects"].empty()) std::fprintf(out, "%10g %7s\n", level["iso"].get<double>(), "-");
  }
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

int measure(const MeasureArgs& args) {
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
  const ChosenSettings chosen = choose_measure_settings(args.settings, info, c);
  processing::MeasureSettings settings = chosen.settings;
  settings.keep_mesh = !args.mesh.empty();
  if (info.size_z < 2) throw BadInput(args.stack + ": a stack needs at least 2 planes to measure (has " + std::to_string(info.size_z) + ")");

  const processing::Grid grid{static_cast<int>(info.size_x), static_cast<int>(info.size_y), info.size_z, voxel[0],
                              voxel[1]};
  const std::vector<double>& levels = chosen.iso_levels;
  if (levels.size() > 1 && !args.mesh.empty()) throw BadInput("--mesh needs a single --iso level");
  // The first level is the report's; the others come from the same pass over the file.
  processing::StreamingMeasurer measurer(
      grid, settings, settings.iso ? nullptr : std::make_unique<StackFileStore>(reader, c));
  std::optional<processing::IsoSeriesMeasurer> others;
  if (levels.size() > 1) others.emplace(grid, settings, std::vector<double>(levels.begin() + 1, levels.end()));
  for (int z = 0; z < info.size_z; ++z) {
    // Shared with the measurer, which keeps the planes it still needs instead of copies.
    const auto plane = std::make_shared<const drivers::Frame>(reader.read_plane(c, z));
    processing::SliceView view{static_cast<int>(plane->width), static_cast<int>(plane->height),
                               plane->format == drivers::PixelFormat::Mono16 ? 16 : 8,
                               plane->pixels.data(), 0};
    // Exact per-plane z from the file when it has it (pinhole writes the stage read-back).
    const double z_um = info.plane_position_z_um(c, z).value_or(z * voxel[2]);
    measurer.push(z, z_um, view, plane);
    if (others) others->push(z, z_um, view);
  }
  if (!args.mesh.empty()) write_mesh(args, measurer);
  const std::string name = info.channel_names[c].empty() ? std::to_string(c) : info.channel_names[c];
  acquisition::StackDescription stack{info.path, static_cast<int>(info.size_x), static_cast<int>(info.size_y),
                                      info.size_z, voxel, info.channel_names};
  nlohmann::json report = acquisition::measurement_report(
      stack, {{name, "", settings, measurer.result(), chosen.source}}, {});
  report["settings"]["psf"] = chosen.psf;
  for (const std::string& w : chosen.warnings) report["warnings"].push_back(w);
  if (others) report["iso_series"] = iso_series_json(name, measurer.result(), others->result());
  if (args.json) {
    std::printf("%s\n", report.dump(2).c_str());
  } else {
    std::printf("stack %s: %ux%ux%d, %d channel(s), voxel %.4f x %.4f x %.4f um, channel %s, iso %g\n",
                info.path.c_str(), info.size_x, info.size_y, info.size_z, info.size_c, voxel[0],
                voxel[1], voxel[2], name.c_str(), report["settings"]["iso"].get<double>());
    // What the stack changed; the record's other settings are the defaults.
    if (!chosen.from_stack.empty()) {
      std::string line;
      for (const std::string& k : chosen.from_stack_not_default) line += (line.empty() ? "" : ", ") + k;
      const std::size_t same = chosen.from_stack.size() - chosen.from_stack_not_default.size();
      if (line.empty()) line = "only the defaults";
      else if (same > 0) line += " (" + std::to_string(same) + " more, as the defaults)";
      std::printf("settings from the stack: %s\n", line.c_str());
    }
    std::printf("%s\n", describe_psf(chosen).c_str());
    for (const std::string& w : chosen.warnings) std::printf("warning: %s\n", w.c_str());
    print_result_table(stdout, report);
    if (others) print_iso_series(stdout, report["iso_series"]);
  }
  return kExitOk;
}

}  // namespace

CLI::App* add_measure_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("measure", "measure the objects of a saved stack (OME-TIFF or TIFF)");
  auto args = std::make_shared<MeasureArgs>();
  auto text = std::make_shared<OptionText>();
  cmd->add_option("STACK", args->stack, "OME-TIFF, ImageJ TIFF or plain multi-page TIFF")->required();
  cmd->add_option("--channel", args->channel, "channel name or 0-based index (default: the first)");
  // Each setting defaults to what the stack recorded for the channel, else the library default.
  MeasureOptions& m = args->settings;
  auto* iso = cmd->add_option("--iso", text->iso,
                              "iso level in grey values, 'auto', or L1,L2,... for a threshold series "
                              "(default: the stack's, else auto)");
  auto* vertices = cmd->add_option("--vertices", text->vertices, "vertex placement (default: the stack's, else exact)")
                       ->check(CLI::IsMember({"exact", "midpoint"}));
  auto* ambiguity = cmd->add_option("--ambiguity", text->ambiguity,
                                    "ambiguous-face rule (default: the stack's, else asymptotic)")
                        ->check(CLI::IsMember({"asymptotic", "larger-volume", "smaller-volume"}));
  auto* prefilter = cmd->add_option("--prefilter", text->prefilter,
                                    "filter applied to every slice first (default: the stack's, else gaussian-3d)")
                        ->check(CLI::IsMember({"none", "median-2d", "median-3d", "gaussian-3d"}));
  auto* gaussian = cmd->add_option("--gaussian-sigma-um", text->gaussian_sigma_um,
                                   "gaussian-3d prefilter sigmas X,Y,Z in um (default: the stack's, else 0.25,0.25,0.25)");
  auto* blur = cmd->add_option("--blur-sigma-um", text->blur_sigma_um,
                               "blur of the data (PSF) as Gaussian sigmas X,Y,Z in um, or 'none': corrects the blur "
                               "bias (default: the stack's, else from its optics metadata, else none)");
  cmd->add_option("--voxel-um", args->voxel_um, "voxel size X,Y,Z in um when the file lacks it");
  auto* min_object = cmd->add_option("--min-object-um3", text->min_object_um3,
                                     "list only objects at least this big (default: the stack's, else 0)")
                         ->check(CLI::NonNegativeNumber);
  auto* axial = cmd->add_option("--axial-scale", text->axial_scale,
                                "z scale for refractive-index mismatch (default: the stack's, else 1)")
                    ->check(CLI::PositiveNumber);
  cmd->add_option("--mesh", args->mesh, "also write the measured surface as binary PLY or STL (by extension)");
  cmd->add_option("--mesh-object", args->mesh_object, "with --mesh: only this object's surface (its id)")
      ->check(CLI::PositiveNumber);
  auto* stride = cmd->add_option("--auto-iso-stride", text->auto_iso_stride,
                                 "iso auto from every N-th plane (N passes: a multi-pass scan's live level; "
                                 "default: the stack's, else 1)")
                     ->check(CLI::PositiveNumber);
  auto* threads = cmd->add_option("--threads", text->threads,
                                  "threads measuring slabs in parallel (the numbers do not depend on it; default 1)")
                      ->check(CLI::Range(1, 64));
  cmd->add_flag("--no-stack-settings", m.ignore_stack_settings,
                "ignore the measurement settings the stack recorded (its optics still give the PSF)");
  cmd->add_flag("--json", args->json, "print the report as JSON (the schema of pinhole scan)");
  cmd->callback([&action, args, text, iso, vertices, ambiguity, prefilter, gaussian, blur, min_object, axial, stride,
                 threads] {
    MeasureOptions& m = args->settings;
    const auto given = [](const CLI::Option* option) { return option->count() > 0; };
    if (given(iso)) m.iso = text->iso;
    if (given(vertices)) m.vertices = text->vertices;
    if (given(ambiguity)) m.ambiguity = text->ambiguity;
    if (given(prefilter)) m.prefilter = text->prefilter;
    if (given(gaussian)) m.gaussian_sigma_um = text->gaussian_sigma_um;
    if (given(blur)) m.blur_sigma_um = text->blur_sigma_um;
    if (given(min_object)) m.min_object_um3 = text->min_object_um3;
    if (given(axial)) m.axial_scale = text->axial_scale;
    if (given(stride)) m.auto_iso_stride = text->auto_iso_stride;
    if (given(threads)) m.threads = text->threads;
    action = [args] {
      try {
        return measure(*args);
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
