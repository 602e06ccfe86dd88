// `pinhole export --imagej STACK OUT.tif`: a copy of a stack for ImageJ
// without Bio-Formats (Debian's imagej), which reads no OME-XML: a hyperstack
// TIFF with its x, y, z calibration and channels (storage/imagej_hyperstack.hpp).
#include <cstdio>

#include "bad_input.hpp"
#include "commands.hpp"
#include "existing_outputs.hpp"
#include "measure_args.hpp"
#include "pinhole/acquisition/storage/imagej_hyperstack.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "pinhole/acquisition/version.hpp"

namespace pinhole::cli {

namespace {

struct ExportArgs {
  std::string stack;
  std::string out;
  bool imagej = false;
  std::string voxel_um;
  bool force = false;
};

int export_stack(const ExportArgs& args) {
  if (!args.imagej) {
    throw BadInput(
        "say which copy to write: --imagej (an ImageJ hyperstack TIFF, the only export so far)");
  }
  refuse_existing_outputs({args.out}, args.force, "OUT file");
  acquisition::StackReader reader(args.stack);
  const acquisition::StackInfo& info = reader.info();
  acquisition::ImageJStack stack;
  stack.width = info.size_x;
  stack.height = info.size_y;
  stack.channels = info.size_c;
  stack.slices = info.size_z;
  stack.format = info.format;
  stack.voxel_um = voxel_size(info, args.voxel_um);
  stack.software = std::string("pinhole ") + acquisition::kVersion;
  acquisition::write_imagej_hyperstack(args.out, stack,
                                       [&](int c, int z) { return reader.read_plane(c, z); });
  std::printf("%s: ImageJ hyperstack of %d channel(s) x %d slices, %ux%u, voxel %g x %g x %g um\n",
              args.out.c_str(), stack.channels, stack.slices, stack.width, stack.height,
              stack.voxel_um[0], stack.voxel_um[1], stack.voxel_um[2]);
  return kExitOk;
}

}  // namespace

CLI::App* add_export_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("export",
                                 "write a copy of a stack for another reader. --imagej: an ImageJ "
                                 "hyperstack TIFF, which ImageJ without "
                                 "Bio-Formats (Debian's imagej) opens with its x, y, z calibration "
                                 "and channels apart; the OME-TIFF itself "
                                 "keeps its calibration and channels in OME-XML, which only "
                                 "Bio-Formats (Fiji, tifffile) reads");
  auto args = std::make_shared<ExportArgs>();
  cmd->add_option("STACK", args->stack, "the stack (OME-TIFF, ImageJ TIFF or plain TIFF)")
      ->required();
  cmd->add_option("OUT", args->out, "the file to write, e.g. bead.imagej.tif")->required();
  cmd->add_flag("--imagej", args->imagej,
                "an ImageJ hyperstack TIFF (planes channel first, then z)");
  cmd->add_option("--voxel-um", args->voxel_um, "voxel size X,Y,Z in um when the stack lacks it");
  add_force_flag(*cmd, args->force, "an OUT file");
  cmd->callback([&action, args] {
    action = [args] {
      try {
        return export_stack(*args);
      } catch (const BadInput& e) {
        std::fprintf(stderr, "pinhole export: %s\n", e.what());
      } catch (const acquisition::TiffError& e) {
        std::fprintf(stderr, "pinhole export: %s\n", e.what());
      }
      return kExitBadInput;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
