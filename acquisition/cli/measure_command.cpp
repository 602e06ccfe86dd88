// `pinhole measure STACK.tif`: re-measures a saved stack with the same measurer
// and the same report schema as a live scan.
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
#include "ellipse_fit_measure.hpp"
#include "filtered_planes.hpp"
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

struct MeasureArgs {
  std::string stack;
  std::string channel;  // name or index; empty = the first
  std::string iso = "auto";
  std::string vertices = "exact";
  std::string ambiguity = "asymptotic";
  std::string voxel_um;  // "X,Y,Z"
  std::string prefilter = "gaussian-3d";  // the library default
  std::string local_operator;  // NAME[:SIZE] per slice before the measurer; empty = none
  std::string method = "marching-cubes";
  EllipseFitOptions ellipse_fit;
  std::string blur_sigma_um;  // "X,Y,Z" or empty
  std::string gaussian_sigma_um;  // "X,Y,Z" or empty = the measurer's default
  double min_object_um3 = 0.0;
  double axial_scale = 1.0;
  int auto_iso_stride = 1;
  int threads = 1;
  bool json = false;
  std::string mesh;     // output .ply / .stl; empty = none
  int mesh_object = -1; // only this object's surface; -1 = all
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

// "X,Y,Z" as three numbers; `option` names the flag in the message.
std::array<double, 3> parse_triple(const std::string& text, const std::string& option, bool allow_zero) {
  std::array<double, 3> v{};
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  const bool parsed = static_cast<bool>(in >> v[0] >> c1 >> v[1] >> c2 >> v[2]) && c1 == ',' &&
                      c2 == ',' && (in >> std::ws).eof();
  bool in_range = true;
  for (double x : v) in_range &= std::isfinite(x) && (allow_zero ? x >= 0 : x > 0);
  if (!parsed || !in_range) {
    throw BadInput(option + " " + text + ": expected three " + (allow_zero ? "non-negative" : "positive") +
                   " numbers X,Y,Z in um");
  }
  return v;
}

std::array<double, 3> voxel_size(const acquisition::StackInfo& info, const std::string& given) {
  if (!given.empty()) return parse_triple(given, "--voxel-um", false);
  if (!info.voxel_um.complete()) {
    throw BadInput(info.path.string() + ": the file does not give the voxel size in physical units; pass --voxel-um X,Y,Z");
  }
  return {*info.voxel_um.x, *info.voxel_um.y, *info.voxel_um.z};
}

// --iso: "auto", a number, or several numbers "L1,L2,..." (a threshold series).
std::vector<double> iso_levels(const std::string& text) {
  std::vector<double> levels;
  if (text == "auto") return levels;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(',', begin);
    const std::string item = text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    std::size_t used = 0;
    double level = 0;
    try {
      level = std::stod(item, &used);
    } catch (const std::exception&) {
    }
    if (item.empty() || used != item.size() || !std::isfinite(level)) {
      throw BadInput("--iso " + text + ": expected 'auto', a number, or numbers separated by commas");
    }
    if (std::find(levels.begin(), levels.end(), level) != levels.end()) {
      throw BadInput("--iso " + text + ": level " + item + " is given twice");
    }
    levels.push_back(level);
    if (end == std::string::npos) return levels;
    begin = end + 1;
  }
}

processing::MeasureSettings settings_of(const MeasureArgs& a) {
  processing::MeasureSettings s;
  if (const std::vector<double> levels = iso_levels(a.iso); !levels.empty()) s.iso = levels.front();
  s.vertices = *processing::parse_vertex_mode(a.vertices);
  s.ambiguity = *processing::parse_ambiguity_mode(a.ambiguity);
  s.prefilter = *processing::parse_prefilter(a.prefilter);
  if (!a.gaussian_sigma_um.empty()) s.gaussian_sigma_um = parse_triple(a.gaussian_sigma_um, "--gaussian-sigma-um", false);
  if (!a.blur_sigma_um.empty()) s.blur_sigma_um = parse_triple(a.blur_sigma_um, "--blur-sigma-um", true);
  s.min_object_um3 = a.min_object_um3;
  s.axial_scale = a.axial_scale;
  s.keep_mesh = !a.mesh.empty();
  s.auto_iso_stride = a.auto_iso_stride;
  s.threads = a.threads;
  return s;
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
  std::optional<processing::LocalOperator> local_operator;
  try {
    if (!args.local_operator.empty()) local_operator = processing::parse_local_operator(args.local_operator);
  } catch (const std::invalid_argument& e) {
    throw BadInput(std::string("--local-operator ") + e.what());
  }
  const FilteredPlanes planes(reader, c, local_operator);
  if (args.method == "ellipse-fit") {
    return measure_ellipse_fit({info, planes, c, voxel, args.iso, args.min_object_um3, args.json}, args.ellipse_fit);
  }
  const processing::MeasureSettings settings = settings_of(args);
  if (info.size_z < 2) throw BadInput(args.stack + ": a stack needs at least 2 planes to measure (has " + std::to_string(info.size_z) + ")");

  const processing::Grid grid{static_cast<int>(info.size_x), static_cast<int>(info.size_y), info.size_z, voxel[0],
                              voxel[1]};
  const std::vector<double> levels = iso_levels(args.iso);
  if (levels.size() > 1 && !args.mesh.empty()) throw BadInput("--mesh needs a single --iso level");
  // The first level is the report's; the others come from the same pass over the file.
  processing::StreamingMeasurer measurer(
      grid, settings, settings.iso ? nullptr : std::make_unique<StackFileStore>(planes));
  std::optional<processing::IsoSeriesMeasurer> others;
  if (levels.size() > 1) others.emplace(grid, settings, std::vector<double>(levels.begin() + 1, levels.end()));
  for (int z = 0; z < info.size_z; ++z) {
    // Shared with the measurer, which keeps the planes it still needs instead of copies.
    const auto plane = std::make_shared<const drivers::Frame>(planes.read(z));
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
  nlohmann::json report = acquisition::measurement_report(stack, {{name, "", settings, measurer.result(), local_operator}}, {});
  if (others) report["iso_series"] = iso_series_json(name, measurer.result(), others->result());
  if (args.json) {
    std::printf("%s\n", report.dump(2).c_str());
  } else {
    std::printf("stack %s: %ux%ux%d, %d channel(s), voxel %.4f x %.4f x %.4f um, channel %s, iso %g\n",
                info.path.c_str(), info.size_x, info.size_y, info.size_z, info.size_c, voxel[0],
                voxel[1], voxel[2], name.c_str(), report["settings"]["iso"].get<double>());
    print_result_table(stdout, report);
    if (others) print_iso_series(stdout, report["iso_series"]);
  }
  return kExitOk;
}

}  // namespace

CLI::App* add_measure_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("measure", "measure the objects of a saved stack (OME-TIFF or TIFF)");
  auto args = std::make_shared<MeasureArgs>();
  cmd->add_option("STACK", args->stack, "OME-TIFF, ImageJ TIFF or plain multi-page TIFF")->required();
  cmd->add_option("--channel", args->channel, "channel name or 0-based index (default: the first)");
  cmd->add_option("--iso", args->iso, "iso level in grey values, 'auto', or L1,L2,... for a threshold series")->capture_default_str();
  cmd->add_option("--vertices", args->vertices, "vertex placement")
      ->check(CLI::IsMember({"exact", "midpoint"}))->capture_default_str();
  cmd->add_option("--ambiguity", args->ambiguity, "ambiguous-face rule")
      ->check(CLI::IsMember({"asymptotic", "larger-volume", "smaller-volume"}))->capture_default_str();
  cmd->add_option("--prefilter", args->prefilter, "filter applied to every slice first")
      ->check(CLI::IsMember({"none", "median-2d", "median-3d", "gaussian-3d"}))->capture_default_str();
  cmd->add_option("--local-operator", args->local_operator,
                  "2-D operator on every slice before anything else: mean, median, maximum (dilation), "
                  "minimum (erosion), opening, closing; NAME or NAME:SIZE, SIZE odd 3..15 (default 3)");
  cmd->add_option("--method", args->method, "marching-cubes, or the report's ellipse-fit cumulative space")
      ->check(CLI::IsMember({"marching-cubes", "ellipse-fit"}))
      ->capture_default_str();
  add_ellipse_fit_options(*cmd, args->ellipse_fit);
  cmd->add_option("--gaussian-sigma-um", args->gaussian_sigma_um, "gaussian-3d prefilter sigmas X,Y,Z in um");
  cmd->add_option("--blur-sigma-um", args->blur_sigma_um,
                  "blur of the data (PSF) as Gaussian sigmas X,Y,Z in um: corrects the blur bias");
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
    action = [args, cmd] {
      try {
        check_method_options(*cmd, args->method == "ellipse-fit");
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
