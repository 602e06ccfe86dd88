// `pinhole calibrate bleedthrough --channels A,B STACK_A STACK_B --out FILE`:
// the bleed-through matrix of a channel pair, from two single-dye stacks
// (single-stain controls) each imaged in both channels with the settings the
// specimen will be: STACK_A holds only the dye of channel A, STACK_B only the
// dye of channel B. Plans (`chondron: {unmixing: {matrix: FILE}}`) and
// `pinhole measure --unmix FILE` use the file (docs/measurement.md).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "existing_outputs.hpp"
#include "measure_args.hpp"
#include "pinhole/acquisition/engine/channel_pair_correction.hpp"
#include "pinhole/acquisition/plan/mixing_matrix_file.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "pinhole/processing/bleed_through_fit.hpp"

namespace pinhole::cli {

namespace {

struct CalibrateArgs {
  std::string channels;  // "A,B"
  std::string dyes;      // "DYE_A,DYE_B", optional
  std::vector<std::string> stacks;
  std::string out;
  bool json = false;
  bool force = false;
};

std::array<std::string, 2> split_pair(const std::string& text, const char* option) {
  const auto comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos || comma == 0 ||
      comma + 1 == text.size()) {
    throw BadInput(std::string(option) + " " + text +
                   ": must be two names separated by a comma, e.g. green,red");
  }
  return {text.substr(0, comma), text.substr(comma + 1)};
}

int named_channel(const acquisition::StackInfo& info, const std::string& name) {
  for (int c = 0; c < info.size_c; ++c)
    if (info.channel_names[static_cast<std::size_t>(c)] == name) return c;
  std::string names;
  for (int c = 0; c < info.size_c; ++c)
    names += (c ? ", " : "") + info.channel_names[static_cast<std::size_t>(c)];
  throw BadInput(info.path.string() + ": has no channel named " + name +
                 " (its channels: " + names + ")");
}

processing::ChannelStack read_channel(acquisition::StackReader& reader, int c) {
  std::vector<drivers::Frame> planes;
  for (int z = 0; z < reader.info().size_z; ++z) planes.push_back(reader.read_plane(c, z));
  std::vector<const drivers::Frame*> pointers;
  for (const auto& p : planes) pointers.push_back(&p);
  return acquisition::channel_stack_of(pointers);
}

int calibrate(const CalibrateArgs& args) {
  if (args.stacks.size() != 2) {
    throw BadInput(
        "needs two stacks: one with only the dye of the first channel, one with only the second's");
  }
  acquisition::MixingMatrixFile file;
  file.channels = split_pair(args.channels, "--channels");
  if (file.channels[0] == file.channels[1])
    throw BadInput("--channels " + args.channels + ": names one channel twice");
  if (!args.dyes.empty()) file.dyes = split_pair(args.dyes, "--dyes");
  for (int d = 0; d < 2; ++d) {
    const std::string& path = args.stacks[static_cast<std::size_t>(d)];
    acquisition::StackReader reader(path);
    const int own = named_channel(reader.info(), file.channels[static_cast<std::size_t>(d)]);
    const int other = named_channel(reader.info(), file.channels[static_cast<std::size_t>(1 - d)]);
    processing::BleedThroughFit fit;
    try {
      fit = processing::fit_bleed_through(read_channel(reader, own), read_channel(reader, other));
    } catch (const std::invalid_argument& e) {
      throw BadInput(path + ": " + e.what());
    }
    file.matrix.m[static_cast<std::size_t>(d)][static_cast<std::size_t>(d)] = 1.0;
    file.matrix.m[static_cast<std::size_t>(1 - d)][static_cast<std::size_t>(d)] = fit.slope;
    file.standard_error[static_cast<std::size_t>(1 - d)][static_cast<std::size_t>(d)] =
        fit.standard_error;
    file.calibration.push_back({file.dyes[static_cast<std::size_t>(d)].empty()
                                    ? "dye of " + file.channels[static_cast<std::size_t>(d)]
                                    : file.dyes[static_cast<std::size_t>(d)],
                                path, fit});
  }
  if (const std::string problem = processing::mixing_matrix_problem(file.matrix);
      !problem.empty()) {
    throw BadInput(args.stacks[0] + ", " + args.stacks[1] + ": " + problem);
  }
  refuse_existing_outputs({args.out}, args.force, "--out");
  acquisition::write_mixing_matrix(file, args.out);
  const auto& m = file.matrix.m;
  const auto& se = file.standard_error;
  if (args.json) {
    nlohmann::json j = {{"schema", "pinhole.bleedthrough-matrix/1"},
                        {"file", args.out},
                        {"channels", file.channels},
                        {"mixing", {{m[0][0], m[0][1]}, {m[1][0], m[1][1]}}},
                        {"standard_error", {{se[0][0], se[0][1]}, {se[1][0], se[1][1]}}},
                        {"condition_number", file.matrix.condition_number()}};
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }
  std::printf("bleed-through matrix %s (channel x dye, each dye in its own channel's units)\n",
              args.out.c_str());
  for (int c = 0; c < 2; ++c) {
    std::printf("  %-10s %8.4f +- %.4f   %8.4f +- %.4f\n", file.channels[std::size_t(c)].c_str(),
                m[c][0], se[c][0], m[c][1], se[c][1]);
  }
  for (const auto& c : file.calibration) {
    std::printf("  %s: %s, %llu bright voxels, dark levels %.2f / %.2f\n", c.dye.c_str(),
                c.stack.c_str(), static_cast<unsigned long long>(c.fit.voxels),
                c.fit.own_background, c.fit.other_background);
  }
  std::printf("  condition number %.3g\n", file.matrix.condition_number());
  return kExitOk;
}

}  // namespace

CLI::App* add_calibrate_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("calibrate", "calibrations measured on reference stacks");
  cmd->require_subcommand(1);
  auto* bleed = cmd->add_subcommand(
      "bleedthrough",
      "the bleed-through matrix of two channels, from a stack of each dye alone (single stains)");
  auto args = std::make_shared<CalibrateArgs>();
  bleed->add_option("--channels", args->channels, "the two channels, A,B (names in the stacks)")
      ->required();
  bleed
      ->add_option("STACKS", args->stacks,
                   "STACK_A (only the dye of channel A) and STACK_B (only B's)")
      ->required()
      ->expected(2);
  bleed->add_option("--out", args->out, "the matrix file to write (YAML)")->required();
  bleed->add_option(
      "--dyes", args->dyes,
      "the dyes of A and B, recorded and checked against plans, e.g. \"CMFDA,Texas Red\"");
  bleed->add_flag("--json", args->json, "print the matrix as JSON");
  add_force_flag(*bleed, args->force, "a matrix file");
  bleed->callback([&action, args] {
    action = [args] {
      try {
        return calibrate(*args);
      } catch (const BadInput& e) {
        std::fprintf(stderr, "pinhole calibrate bleedthrough: %s\n", e.what());
      } catch (const acquisition::TiffError& e) {
        std::fprintf(stderr, "pinhole calibrate bleedthrough: %s\n", e.what());
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "pinhole calibrate bleedthrough: %s\n", e.what());
      }
      return kExitBadInput;
    };
  });
  return cmd;
}

}  // namespace pinhole::cli
