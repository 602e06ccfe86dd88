#pragma once
// The bleed-through matrix of a channel pair, as `pinhole calibrate
// bleedthrough` writes it and plans (`chondron: {unmixing: {matrix: FILE}}`)
// and `pinhole measure --unmix FILE` read it:
//
//   kind: bleedthrough-matrix
//   channels: [green, red]          # the plan's channel names, in the matrix's order
//   dyes: [CMFDA, Texas Red]        # the dye each channel is meant for
//   mixing: [[1, 0.075], [0.030, 1]]          # mixing[c][d], processing/spectral_unmixing.hpp
//   standard_error: [[0, 0.0004], [0.0003, 0]]
//   calibration: [{dye: CMFDA, stack: FILE, voxels: N, ...}, ...]   # where it came from
//
// Every problem is a drivers::ConfigError naming the file, the key and what is
// wrong (a matrix of the wrong size, a singular or near-singular matrix, ...).

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "pinhole/processing/bleed_through_fit.hpp"
#include "pinhole/processing/spectral_unmixing.hpp"

namespace pinhole::acquisition {

// What one single-dye stack gave: the dye, the file, and the fit of the other channel.
struct BleedThroughCalibration {
  std::string dye;
  std::filesystem::path stack;
  processing::BleedThroughFit fit;
};

struct MixingMatrixFile {
  std::filesystem::path source;  // the file read (empty for one not yet written)
  std::array<std::string, 2> channels;
  std::array<std::string, 2> dyes;
  processing::MixingMatrix matrix;
  std::array<std::array<double, 2>, 2> standard_error{};
  std::vector<BleedThroughCalibration> calibration;

  // The index of `channel` in `channels`, -1 when the matrix does not name it.
  int channel_index(const std::string& channel) const;
};

MixingMatrixFile load_mixing_matrix(const std::filesystem::path& path);
// Writes the file (YAML, as above); std::runtime_error when it cannot be written.
void write_mixing_matrix(const MixingMatrixFile& file, const std::filesystem::path& path);

}  // namespace pinhole::acquisition
