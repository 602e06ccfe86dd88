// `pinhole psf STACK`: the blur (PSF) a saved stack carries, read from its own
// object boundaries, with its uncertainty: what `pinhole measure
// --blur-sigma-um estimate` would use (docs/measurement.md, "PSF from the data").
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "measure_args.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "psf_estimate_option.hpp"

namespace pinhole::cli {

namespace {

struct PsfArgs {
  std::string stack, channel, voxel_um;
  bool json = false;
};

int estimate(const PsfArgs& args) {
  acquisition::StackReader reader(args.stack);
  const acquisition::StackInfo& info = reader.info();
  const int c = channel_index(info, args.channel);
  const auto voxel = voxel_size(info, args.voxel_um);
  const processing::PsfEstimate e = estimate_stack_psf(reader, c, voxel);
  const std::string name = info.channel_names[std::size_t(c)].empty()
                               ? std::to_string(c)
                               : info.channel_names[std::size_t(c)];
  if (args.json) {
    nlohmann::json j = psf_json(e);
    j["schema"] = "pinhole.psf-estimate/1";
    j["stack"] = info.path.string();
    j["channel"] = name;
    j["voxel_um"] = voxel;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("stack %s: %ux%ux%d, voxel %.4f x %.4f x %.4f um, channel %s\n", info.path.c_str(),
                info.size_x, info.size_y, info.size_z, voxel[0], voxel[1], voxel[2], name.c_str());
    std::printf("blur estimated from the data: %s\n", describe_psf(e).c_str());
    std::printf("measure with: --blur-sigma-um %.4g,%.4g,%.4g\n", e.sigma_xy_um, e.sigma_xy_um,
                e.sigma_z_um);
  }
  return kExitOk;
}

}  // namespace

CLI::App* add_psf_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "psf", "estimate the blur (PSF) of a saved stack from its own object boundaries");
  auto args = std::make_shared<PsfArgs>();
  cmd->add_option("STACK", args->stack, "OME-TIFF, ImageJ TIFF or plain multi-page TIFF")
      ->required();
  cmd->add_option("--channel", args->channel, "channel name or 0-based index (default: the first)");
  cmd->add_option("--voxel-um", args->voxel_um, "voxel size X,Y,Z in um when the file lacks it");
  cmd->add_flag("--json", args->json, "print the estimate as JSON");
  cmd->callback([&action, args] {
    action = [args] {
      try {
        return estimate(*args);
      } catch (const BadInput& e) {
        std::fprintf(stderr, "pinhole psf: %s\n", e.what());
      } catch (const acquisition::TiffError& e) {
        std::fprintf(stderr, "pinhole psf: %s\n", e.what());
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "pinhole psf: %s: %s\n", args->stack.c_str(), e.what());
      }
      return kExitBadInput;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
